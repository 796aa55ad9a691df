#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include <sceto/workspace.hpp>

#include "finite_difference.hpp"

using Catch::Matchers::Contains;

TEST_CASE("g maps the box onto the unit box and back") {
  const sceto::Workspace<2> workspace({0.0, -1.0}, {3.5, 3.5});
  CHECK(workspace.to_unit(Eigen::Vector2d(0.0, -1.0)).isApprox(Eigen::Vector2d(0.0, 0.0)));
  CHECK(workspace.to_unit(Eigen::Vector2d(3.5, 3.5)).isApprox(Eigen::Vector2d(1.0, 1.0)));
  CHECK(workspace.to_unit(Eigen::Vector2d(1.75, 1.25)).isApprox(Eigen::Vector2d(0.5, 0.5)));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d x = sceto_test::random_vector(rng, 2, -2.0, 5.0);
    CHECK(workspace.from_unit(workspace.to_unit(x)).isApprox(x, 1e-14));
  }
  CHECK(workspace.extent().isApprox(Eigen::Vector2d(3.5, 4.5)));
}

TEST_CASE("the Jacobian of g matches finite differences, also through a state") {
  const sceto::Workspace<3> workspace({-1.0, 0.0, 2.0}, {1.0, 0.5, 7.0});
  const Eigen::Vector3d x(0.3, 0.2, 4.0);
  const Eigen::MatrixXd numeric = sceto_test::numeric_jacobian(
      [&](const Eigen::VectorXd& p) { return Eigen::VectorXd(workspace.to_unit(p)); }, x);
  CHECK(sceto_test::relative_error(Eigen::MatrixXd(workspace.unit_jacobian()), numeric) <= 1e-9);

  const Eigen::Matrix<double, 6, 1> state = (Eigen::Matrix<double, 6, 1>() << 0.3, 0.2, 4.0, 1.0, 2.0, 3.0).finished();
  const Eigen::MatrixXd numeric_state = sceto_test::numeric_jacobian(
      [&](const Eigen::VectorXd& s) { return Eigen::VectorXd(workspace.to_unit(s.head<3>())); }, state);
  CHECK(sceto_test::relative_error(Eigen::MatrixXd(workspace.unit_jacobian_of_state<6>()), numeric_state) <= 1e-9);
}

TEST_CASE("contains is true on the closed box only") {
  const sceto::Workspace<2> workspace({0.0, 0.0}, {1.0, 2.0});
  CHECK(workspace.contains(Eigen::Vector2d(0.0, 2.0)));
  CHECK(workspace.contains(Eigen::Vector2d(0.5, 1.0)));
  CHECK_FALSE(workspace.contains(Eigen::Vector2d(-1e-9, 1.0)));
  CHECK_FALSE(workspace.contains(Eigen::Vector2d(0.5, 2.0 + 1e-9)));
}

TEST_CASE("an empty, inverted or non-finite box is rejected with the offending axis") {
  using W = sceto::Workspace<2>;
  CHECK_THROWS_WITH(W({0.0, 1.0}, {1.0, 1.0}), Contains("upper[1]") && Contains("empty or inverted"));
  CHECK_THROWS_WITH(W({2.0, 0.0}, {1.0, 1.0}), Contains("upper[0]") && Contains("lower[0]"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(W({0.0, nan}, {1.0, 1.0}), Contains("lower[1]") && Contains("finite"));
  CHECK_THROWS_AS(W({0.0, 0.0}, {std::numeric_limits<double>::infinity(), 1.0}), std::invalid_argument);
}
