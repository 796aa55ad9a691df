#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include <sceto/dynamics.hpp>

#include "finite_difference.hpp"

using Catch::Matchers::Contains;

namespace {

template <class Model>
void check_jacobians(const Model& model, std::mt19937& rng) {
  using State = typename Model::State;
  using Control = typename Model::Control;
  for (int trial = 0; trial < 10; ++trial) {
    const State x = sceto_test::random_vector(rng, Model::state_dim, -2.0, 2.0);
    const Control u = sceto_test::random_vector(rng, Model::control_dim, -3.0, 3.0);
    typename Model::StateJacobian A;
    typename Model::ControlJacobian B;
    const State next = model.step(x, u, A, B);
    CHECK((next - model.step(x, u)).cwiseAbs().maxCoeff() == 0.0);
    const Eigen::MatrixXd numeric_A = sceto_test::numeric_jacobian(
        [&](const Eigen::VectorXd& s) { return Eigen::VectorXd(model.step(State(s), u)); }, x);
    const Eigen::MatrixXd numeric_B = sceto_test::numeric_jacobian(
        [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(model.step(x, Control(v))); }, u);
    CHECK(sceto_test::relative_error(Eigen::MatrixXd(A), numeric_A) <= 1e-6);
    CHECK(sceto_test::relative_error(Eigen::MatrixXd(B), numeric_B) <= 1e-6);
  }
}

// A model's length entries are those its step commutes with scaling: f(S x, S u) = S f(x, u)
// with S the length unit on those entries and 1 on the rest (see dynamics.hpp).
template <class Model>
void check_length_entries(const Model& model, std::mt19937& rng) {
  using State = typename Model::State;
  using Control = typename Model::Control;
  const State state_entries = Model::length_state_entries();
  const Control control_entries = Model::length_control_entries();
  CHECK(state_entries.template head<Model::position_dim>() == Eigen::Matrix<double, Model::position_dim, 1>::Ones());
  for (const double unit : {1e-3, 7.0}) {
    const State state_unit = (state_entries.array() * (unit - 1.0) + 1.0).matrix();
    const Control control_unit = (control_entries.array() * (unit - 1.0) + 1.0).matrix();
    const State x = sceto_test::random_vector(rng, Model::state_dim, -2.0, 2.0);
    const Control u = sceto_test::random_vector(rng, Model::control_dim, -3.0, 3.0);
    const State scaled = model.step(State(x.cwiseProduct(state_unit)), Control(u.cwiseProduct(control_unit)));
    const State expected = model.step(x, u).cwiseProduct(state_unit);
    CHECK((scaled - expected).cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + expected.cwiseAbs().maxCoeff()));
  }
}

}  // namespace

TEST_CASE("each model names its length entries, which its step scales with") {
  std::mt19937 rng(8);
  CHECK(sceto::SingleIntegrator<3>::length_state_entries() == Eigen::Vector3d::Ones());
  check_length_entries(sceto::SingleIntegrator<3>(0.1), rng);
  CHECK(sceto::DoubleIntegrator<2>::length_control_entries() == Eigen::Vector2d::Ones());
  check_length_entries(sceto::DoubleIntegrator<2>(0.1), rng);
  // The heading and the turn rate are angles.
  CHECK(sceto::Unicycle::length_state_entries() == Eigen::Vector3d(1.0, 1.0, 0.0));
  CHECK(sceto::Unicycle::length_control_entries() == Eigen::Vector2d(1.0, 0.0));
  check_length_entries(sceto::Unicycle(0.1), rng);
}

TEST_CASE("single integrator: x+ = x + dt u") {
  const sceto::SingleIntegrator<2> model(0.1);
  STATIC_REQUIRE(sceto::SingleIntegrator<2>::state_dim == 2);
  STATIC_REQUIRE(sceto::SingleIntegrator<2>::position_dim == 2);
  const Eigen::Vector2d next = model.step(Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(3.0, -6.0));
  CHECK(next.isApprox(Eigen::Vector2d(1.3, 1.4), 1e-15));
  std::mt19937 rng(1);
  check_jacobians(model, rng);
  check_jacobians(sceto::SingleIntegrator<3>(0.05), rng);
}

TEST_CASE("double integrator: exact constant-acceleration step") {
  const sceto::DoubleIntegrator<2> model(0.5);
  STATIC_REQUIRE(sceto::DoubleIntegrator<2>::state_dim == 4);
  STATIC_REQUIRE(sceto::DoubleIntegrator<2>::control_dim == 2);
  sceto::DoubleIntegrator<2>::State x;
  x << 1.0, 0.0, 2.0, -1.0;
  const auto next = model.step(x, Eigen::Vector2d(4.0, 0.0));
  // p + dt v + dt^2/2 a = 1 + 1 + 0.5, 0 - 0.5 + 0; v + dt a = 4, -1.
  CHECK(next.isApprox(sceto::DoubleIntegrator<2>::State(2.5, -0.5, 4.0, -1.0), 1e-15));
  // Two steps of constant acceleration land where the continuous motion does.
  const auto twice = model.step(model.step(x, Eigen::Vector2d(4.0, 0.0)), Eigen::Vector2d(4.0, 0.0));
  CHECK(twice[0] == Approx(1.0 + 2.0 * 1.0 + 0.5 * 4.0 * 1.0));
  std::mt19937 rng(2);
  check_jacobians(model, rng);
}

TEST_CASE("double integrator: the path within a step is the chord less tau (1 - tau) step_bow") {
  const double dt = 0.3;
  const sceto::DoubleIntegrator<3> model(dt);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  for (int trial = 0; trial < 20; ++trial) {
    sceto::DoubleIntegrator<3>::State x;
    for (int i = 0; i < 6; ++i) x[i] = value(rng);
    const Eigen::Vector3d u(value(rng), value(rng), value(rng));
    const Eigen::Vector3d from = x.head<3>(), to = model.step(x, u).head<3>(), bow = model.step_bow(u);
    for (double tau : {0.0, 0.1, 0.5, 0.8, 1.0}) {
      // Constant acceleration from the step's start: p + t v + t^2 u / 2 at t = tau dt.
      const double t = tau * dt;
      const Eigen::Vector3d flown = from + t * x.tail<3>() + 0.5 * t * t * u;
      CHECK((flown - ((1.0 - tau) * from + tau * to - tau * (1.0 - tau) * bow)).norm() < 1e-14);
    }
  }
}

TEST_CASE("unicycle: forward Euler in heading") {
  const sceto::Unicycle model(0.1);
  const auto next = model.step(sceto::Unicycle::State(0.0, 0.0, M_PI / 2.0), sceto::Unicycle::Control(2.0, 1.0));
  CHECK(next[0] == Approx(0.0).margin(1e-15));
  CHECK(next[1] == Approx(0.2));
  CHECK(next[2] == Approx(M_PI / 2.0 + 0.1));
  CHECK(sceto::position_of<sceto::Unicycle>(next).isApprox(Eigen::Vector2d(next[0], next[1])));
  std::mt19937 rng(3);
  check_jacobians(model, rng);
}

TEST_CASE("a non-positive or non-finite time step is rejected") {
  CHECK_THROWS_WITH(sceto::SingleIntegrator<2>(0.0), Contains("SingleIntegrator") && Contains("dt"));
  CHECK_THROWS_WITH(sceto::DoubleIntegrator<2>(-0.1), Contains("DoubleIntegrator") && Contains("-0.1"));
  CHECK_THROWS_WITH(sceto::Unicycle(std::nan("")), Contains("Unicycle") && Contains("dt"));
}
