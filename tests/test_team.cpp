#include <catch2/catch.hpp>

#include <random>

#include <sceto/dynamics.hpp>
#include <sceto/team.hpp>

#include "finite_difference.hpp"

namespace {

using Robot = sceto::DoubleIntegrator<2>;
using Trio = sceto::Team<Robot, 3>;

}  // namespace

TEST_CASE("a team stacks its robots' sizes") {
  STATIC_REQUIRE(Trio::robots == 3);
  STATIC_REQUIRE(Trio::state_dim == 12);
  STATIC_REQUIRE(Trio::control_dim == 6);
  STATIC_REQUIRE(Trio::position_dim == 2);
  STATIC_REQUIRE(sceto::robot_count<Trio> == 3);
  STATIC_REQUIRE(sceto::robot_count<Robot> == 1);
  STATIC_REQUIRE(sceto::robot_state_offset<Trio>(2) == 8);
  STATIC_REQUIRE(sceto::robot_state_offset<Robot>(0) == 0);
}

namespace {

// A model that says nothing of its units.
struct Unitless {
  static constexpr int state_dim = 2, control_dim = 2, position_dim = 2;
  using State = Eigen::Vector2d;
  using Control = Eigen::Vector2d;
  using StateJacobian = Eigen::Matrix2d;
  using ControlJacobian = Eigen::Matrix2d;
};

}  // namespace

TEST_CASE("a team's length entries are its robots', where they name them") {
  using Pair = sceto::Team<sceto::Unicycle, 2>;
  Eigen::Matrix<double, 6, 1> states;
  states << 1.0, 1.0, 0.0, 1.0, 1.0, 0.0;
  CHECK(Pair::length_state_entries() == states);
  CHECK(Pair::length_control_entries() == Eigen::Vector4d(1.0, 0.0, 1.0, 0.0));
  CHECK(Trio::length_state_entries() == Trio::State::Ones());
  STATIC_REQUIRE(sceto::detail::HasLengthEntries<Trio>::value);
  STATIC_REQUIRE(!sceto::detail::HasLengthEntries<sceto::Team<Unitless, 2>>::value);
}

TEST_CASE("each robot of a team moves by its own dynamics") {
  const Robot robot(0.1);
  const Trio team(robot);
  std::mt19937 rng(4);
  const Trio::State x = sceto_test::random_vector(rng, Trio::state_dim, -2.0, 2.0);
  const Trio::Control u = sceto_test::random_vector(rng, Trio::control_dim, -3.0, 3.0);
  const Trio::State next = team.step(x, u);
  for (int r = 0; r < 3; ++r) {
    const Robot::State alone = robot.step(x.segment<4>(4 * r), u.segment<2>(2 * r));
    CHECK((next.segment<4>(4 * r) - alone).cwiseAbs().maxCoeff() == 0.0);
  }
  CHECK(Trio::stack({x.segment<4>(0), x.segment<4>(4), x.segment<4>(8)}) == x);
}

TEST_CASE("a team's Jacobians are block diagonal and match finite differences") {
  const Trio team(Robot(0.1));
  std::mt19937 rng(5);
  const Trio::State x = sceto_test::random_vector(rng, Trio::state_dim, -2.0, 2.0);
  const Trio::Control u = sceto_test::random_vector(rng, Trio::control_dim, -3.0, 3.0);
  Trio::StateJacobian A;
  Trio::ControlJacobian B;
  team.step(x, u, A, B);
  const double h = 1e-6;
  for (int i = 0; i < Trio::state_dim; ++i) {
    Trio::State plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    const Trio::State column = (team.step(plus, u) - team.step(minus, u)) / (2 * h);
    CHECK((A.col(i) - column).cwiseAbs().maxCoeff() <= 1e-8);
  }
  for (int i = 0; i < Trio::control_dim; ++i) {
    Trio::Control plus = u, minus = u;
    plus[i] += h;
    minus[i] -= h;
    const Trio::State column = (team.step(x, plus) - team.step(x, minus)) / (2 * h);
    CHECK((B.col(i) - column).cwiseAbs().maxCoeff() <= 1e-8);
  }
  CHECK(A.block<4, 4>(0, 4).isZero());
  CHECK(B.block<4, 2>(4, 0).isZero());
}
