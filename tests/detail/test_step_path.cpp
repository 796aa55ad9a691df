#include <catch2/catch.hpp>

#include <sceto/detail/step_path.hpp>
#include <sceto/dynamics.hpp>
#include <sceto/team.hpp>

TEST_CASE("only models whose path within a step leaves the chord bow") {
  STATIC_REQUIRE(sceto::detail::bows_within_step<sceto::DoubleIntegrator<2>>::value);
  STATIC_REQUIRE(sceto::detail::bows_within_step<sceto::DoubleIntegrator<3>>::value);
  STATIC_REQUIRE_FALSE(sceto::detail::bows_within_step<sceto::SingleIntegrator<2>>::value);
  STATIC_REQUIRE_FALSE(sceto::detail::bows_within_step<sceto::Unicycle>::value);
}

TEST_CASE("a robot's bow is dt^2 u / 2 of its own controls, alone or in a team") {
  const sceto::DoubleIntegrator<2> robot(0.2);
  CHECK(sceto::detail::robot_step_bow(robot, Eigen::Vector2d(3.0, -1.0), 0).isApprox(Eigen::Vector2d(0.06, -0.02), 1e-15));
  using Team = sceto::Team<sceto::DoubleIntegrator<2>, 3>;
  const Team team(robot);
  Team::Control u;
  u << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0;
  for (int r = 0; r < 3; ++r) {
    CHECK(sceto::detail::robot_step_bow(team, u, r).isApprox(0.02 * u.segment<2>(2 * r), 1e-15));
  }
  using Walkers = sceto::Team<sceto::SingleIntegrator<2>, 2>;
  CHECK(sceto::detail::robot_step_bow(Walkers(sceto::SingleIntegrator<2>(0.1)), Walkers::Control::Ones(), 1).isZero(0.0));
  CHECK(sceto::detail::step_bow_jacobian(robot).isApprox(0.02 * Eigen::Matrix2d::Identity(), 1e-15));
}
