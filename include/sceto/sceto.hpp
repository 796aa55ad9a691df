#pragma once

// sceto: safety-critical ergodic trajectory optimization. This header includes the whole
// public API; single_include/sceto/sceto.hpp is the same API in one file.

#include <sceto/version.hpp>

#include <sceto/basis.hpp>
#include <sceto/measure.hpp>
#include <sceto/metric.hpp>
#include <sceto/workspace.hpp>
#include <sceto/dynamics.hpp>
#include <sceto/team.hpp>
#include <sceto/barrier.hpp>
#include <sceto/problem.hpp>
#include <sceto/certificate.hpp>
#include <sceto/solver_settings.hpp>
#include <sceto/solver.hpp>
#include <sceto/dense_problem.hpp>

#include <sceto/crazyflie.hpp>
