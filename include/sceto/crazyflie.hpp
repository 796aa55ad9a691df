#pragma once

// The Crazyflie protocol layer: CRTP packets, the commands sceto's flights send, and the CPX
// and syslink framings of a wired UART link. Standard library only, no operating-system calls;
// examples/sceto_crazyflie.cpp puts it on a serial port.

#include <sceto/crazyflie/little_endian.hpp>
#include <sceto/crazyflie/crtp.hpp>
#include <sceto/crazyflie/setpoints.hpp>
#include <sceto/crazyflie/high_level.hpp>
#include <sceto/crazyflie/cpx.hpp>
#include <sceto/crazyflie/syslink.hpp>
#include <sceto/crazyflie/packet_description.hpp>
