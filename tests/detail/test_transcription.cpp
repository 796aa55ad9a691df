#include <random>

#include <catch2/catch.hpp>

#include <sceto/detail/transcription.hpp>
#include <sceto/dynamics.hpp>

#include "finite_difference.hpp"
#include "lab_fixture.hpp"

namespace {

using Model = sceto::DoubleIntegrator<2>;
using Basis = sceto::CosineBasis<2, 4>;
using LabProblem = sceto::Problem<Model, Basis>;
using Transcribed = sceto::detail::TranscribedProblem<Model, Basis>;

LabProblem small_lab(sceto::SafetyConstraint safety, sceto::WorkspaceBound bound) {
  LabProblem problem(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}), sceto::TargetMeasure<Basis>::uniform(), 12);
  problem.set_start(Model::State(0.1, 0.0, 0.0, 0.0)).set_goal(Model::State(2.0, 3.2, 0.0, 0.0)).set_control_bound(6.0);
  problem.set_safety(safety, 0.3).set_workspace_bound(bound);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  return problem;
}

}  // namespace

TEST_CASE("the transcribed objective gradient and constraint Jacobians match finite differences") {
  for (auto safety : {sceto::SafetyConstraint::dcbf, sceto::SafetyConstraint::distance}) {
    for (auto bound : {sceto::WorkspaceBound::penalty, sceto::WorkspaceBound::constraint}) {
      const LabProblem problem = small_lab(safety, bound);
      Transcribed nlp(problem);
      std::mt19937 rng(3);
      const Eigen::VectorXd z = sceto_test::random_vector(rng, nlp.size(), -1.2, 3.8);
      Eigen::VectorXd gradient(nlp.size()), eq(nlp.equalities()), in(nlp.inequalities());
      nlp.evaluate(z, gradient, eq, in);
      const Eigen::VectorXd numeric = sceto_test::numeric_gradient(
          [&](const Eigen::VectorXd& p) {
            Eigen::VectorXd e(nlp.equalities()), i(nlp.inequalities());
            return nlp.evaluate_values(p, e, i);
          },
          z);
      CHECK(sceto_test::relative_error(gradient, numeric) <= 1e-6);
      // C^T y_eq + G^T y_in against the gradient of y_eq . c + y_in . g.
      const Eigen::VectorXd y_eq = sceto_test::random_vector(rng, nlp.equalities(), -1.0, 1.0);
      const Eigen::VectorXd y_in = sceto_test::random_vector(rng, nlp.inequalities(), 0.0, 1.0);
      Eigen::VectorXd product = Eigen::VectorXd::Zero(nlp.size());
      nlp.evaluate(z, gradient, eq, in);
      nlp.add_jacobian_transpose(y_eq, y_in, product);
      const Eigen::VectorXd numeric_product = sceto_test::numeric_gradient(
          [&](const Eigen::VectorXd& p) {
            Eigen::VectorXd e(nlp.equalities()), i(nlp.inequalities());
            nlp.evaluate_values(p, e, i);
            return y_eq.dot(e) + y_in.dot(i);
          },
          z);
      CHECK(sceto_test::relative_error(product, numeric_product) <= 1e-6);
    }
  }
}
