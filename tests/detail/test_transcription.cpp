#include <random>

#include <catch2/catch.hpp>

#include <sceto/detail/transcription.hpp>
#include <sceto/dynamics.hpp>
#include <sceto/team.hpp>

#include "finite_difference.hpp"
#include "lab_fixture.hpp"

namespace {

using Model = sceto::DoubleIntegrator<2>;
using Basis = sceto::CosineBasis<2, 4>;
using LabProblem = sceto::Problem<Model, Basis>;

using TeamModel = sceto::Team<sceto::DoubleIntegrator<2>, 3>;
using TeamProblem = sceto::Problem<TeamModel, Basis>;

template <class Robot>
typename Robot::State at(double x, double y) {
  typename Robot::State state = Robot::State::Zero();
  state.template head<2>() << x, y;
  return state;
}

// Three robots in the lab with a separation larger than their random positions keep, so that
// the pair rows are active and inactive in a mix.
template <class Robot = Model>
sceto::Problem<sceto::Team<Robot, 3>, Basis> small_team(sceto::SafetyConstraint safety, sceto::WorkspaceBound bound) {
  using Team = sceto::Team<Robot, 3>;
  sceto::Problem<Team, Basis> problem(Team(Robot(0.1)), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                      sceto::TargetMeasure<Basis>::uniform(), 10);
  problem.set_start(Team::stack({at<Robot>(0.1, 0.0), at<Robot>(3.3, -0.8), at<Robot>(0.5, -0.8)}))
      .set_goal(Team::stack({at<Robot>(2.0, 3.2), at<Robot>(0.2, 3.3), at<Robot>(3.0, 3.3)}))
      .set_control_bound(6.0)
      .set_separation(0.8);
  problem.set_safety(safety, 0.3).set_workspace_bound(bound);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  return problem;
}

template <class Robot = Model>
sceto::Problem<Robot, Basis> small_lab(sceto::SafetyConstraint safety, sceto::WorkspaceBound bound) {
  sceto::Problem<Robot, Basis> problem(Robot(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                       sceto::TargetMeasure<Basis>::uniform(), 12);
  problem.set_start(at<Robot>(0.1, 0.0)).set_goal(at<Robot>(2.0, 3.2)).set_control_bound(6.0);
  problem.set_safety(safety, 0.3).set_workspace_bound(bound);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  return problem;
}

}  // namespace

template <class ProblemType>
void check_derivatives(const ProblemType& problem) {
      sceto::detail::TranscribedProblem<typename ProblemType::ModelType, typename ProblemType::BasisType> nlp(problem);
      std::mt19937 rng(3);
      const Eigen::VectorXd z = sceto_test::random_vector(rng, nlp.size(), -1.2, 3.8);
      Eigen::VectorXd gradient(nlp.size()), eq(nlp.equalities()), in(nlp.inequalities());
      nlp.evaluate(z, gradient, eq, in);
      const Eigen::VectorXd numeric = sceto_test::numeric_gradient(
          [&](const Eigen::VectorXd& p) {
            Eigen::VectorXd g(nlp.size()), e(nlp.equalities()), i(nlp.inequalities());
            return nlp.evaluate(p, g, e, i);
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
            Eigen::VectorXd g(nlp.size()), e(nlp.equalities()), i(nlp.inequalities());
            nlp.evaluate(p, g, e, i);
            return y_eq.dot(e) + y_in.dot(i);
          },
          z);
      CHECK(sceto_test::relative_error(product, numeric_product) <= 1e-6);
}

TEST_CASE("the transcribed objective gradient and constraint Jacobians match finite differences") {
  for (auto safety : {sceto::SafetyConstraint::dcbf, sceto::SafetyConstraint::distance}) {
    for (auto bound : {sceto::WorkspaceBound::penalty, sceto::WorkspaceBound::constraint}) {
      check_derivatives(small_lab(safety, bound));
    }
  }
}

TEST_CASE("a team's gradients and Jacobians, pairwise separation rows included, match finite differences") {
  for (auto safety : {sceto::SafetyConstraint::dcbf, sceto::SafetyConstraint::distance}) {
    for (auto bound : {sceto::WorkspaceBound::penalty, sceto::WorkspaceBound::constraint}) {
      const TeamProblem problem = small_team(safety, bound);
      check_derivatives(problem);
      sceto::detail::TranscribedProblem<TeamModel, Basis> nlp(problem);
      // Rows: bounds, obstacle conditions and segments per robot, then per pair the separation
      // and, in DCBF mode (segment safety), its segment minima, then the workspace.
      const int T = problem.horizon(), pairs = 3, obstacles = 13;
      const int segment_rows = safety == sceto::SafetyConstraint::dcbf ? 1 : 0;
      const int workspace_rows = bound == sceto::WorkspaceBound::constraint ? 2 * 2 * T * 3 : 0;
      CHECK(nlp.inequalities() == 12 * (T - 1) + (1 + segment_rows) * (3 * obstacles + pairs) * (T - 1) + workspace_rows);
    }
  }
}

template <class ProblemType>
void check_products(const ProblemType& problem) {
    sceto::detail::TranscribedProblem<typename ProblemType::ModelType, typename ProblemType::BasisType> nlp(problem);
    std::mt19937 rng(5);
    const Eigen::VectorXd z = sceto_test::random_vector(rng, nlp.size(), -1.2, 3.8);
    Eigen::VectorXd gradient(nlp.size()), eq(nlp.equalities()), in(nlp.inequalities());
    nlp.evaluate(z, gradient, eq, in);

    // y . (G d) = (G^T y) . d for the transpose the gradients were checked with.
    const Eigen::VectorXd d = sceto_test::random_vector(rng, nlp.size(), -1.0, 1.0);
    const Eigen::VectorXd y_in = sceto_test::random_vector(rng, nlp.inequalities(), -1.0, 1.0);
    Eigen::VectorXd jacobian_d = Eigen::VectorXd::Zero(nlp.inequalities());
    nlp.add_inequality_jacobian_product(d, jacobian_d);
    Eigen::VectorXd transposed = Eigen::VectorXd::Zero(nlp.size());
    nlp.add_jacobian_transpose(Eigen::VectorXd::Zero(nlp.equalities()), y_in, transposed);
    CHECK(y_in.dot(jacobian_d) == Approx(transposed.dot(d)).epsilon(1e-12));
    // ... and against a central difference of g along d.
    Eigen::VectorXd g(nlp.size()), e(nlp.equalities()), plus(nlp.inequalities()), minus(nlp.inequalities());
    const double h = 1e-6;
    nlp.evaluate(z + h * d, g, e, plus);
    nlp.evaluate(z - h * d, g, e, minus);
    const Eigen::VectorXd numeric = (plus - minus) / (2.0 * h);
    CHECK(sceto_test::relative_error(jacobian_d, numeric) <= 1e-5);
    nlp.evaluate(z, gradient, eq, in);

    // The product with the Newton matrix undoes the Newton solve.
    const Eigen::VectorXd w_eq = Eigen::VectorXd::Constant(nlp.equalities(), 10.0);
    Eigen::VectorXd w_in(nlp.inequalities());
    for (Eigen::Index j = 0; j < w_in.size(); ++j) w_in[j] = j % 3 == 0 ? 10.0 : 0.0;
    const Eigen::VectorXd multipliers = sceto_test::random_vector(rng, nlp.inequalities(), 0.0, 1.0);
    const Eigen::VectorXd rhs = sceto_test::random_vector(rng, nlp.size(), -1.0, 1.0);
    Eigen::VectorXd direction(nlp.size()), product(nlp.size());
    REQUIRE(nlp.newton_direction(multipliers, w_eq, w_in, 1e-6, rhs, direction));
    nlp.apply_newton_matrix(direction, product);
    CHECK((product - rhs).cwiseAbs().maxCoeff() <= 1e-8 * (1.0 + rhs.cwiseAbs().maxCoeff()));
    // A further right-hand side reuses the factorisation.
    const Eigen::VectorXd other_rhs = sceto_test::random_vector(rng, nlp.size(), -1.0, 1.0);
    Eigen::VectorXd other(nlp.size());
    nlp.solve_newton(other_rhs, other);
    nlp.apply_newton_matrix(other, product);
    CHECK((product - other_rhs).cwiseAbs().maxCoeff() <= 1e-8 * (1.0 + other_rhs.cwiseAbs().maxCoeff()));

    // The inequality part of the Newton matrix is G^T W G: assembled with and without the
    // weights W, the two matrices differ by exactly that. Without multipliers there is no
    // barrier curvature, whose treatment would depend on whether each matrix factorises.
    const Eigen::VectorXd no_multipliers = Eigen::VectorXd::Zero(nlp.inequalities());
    Eigen::VectorXd without_weights(nlp.size());
    REQUIRE(nlp.newton_direction(no_multipliers, w_eq, Eigen::VectorXd::Zero(nlp.inequalities()), 1e-6, rhs, direction));
    nlp.apply_newton_matrix(d, without_weights);
    REQUIRE(nlp.newton_direction(no_multipliers, w_eq, w_in, 1e-6, rhs, direction));
    nlp.apply_newton_matrix(d, product);
    const Eigen::VectorXd weighted = w_in.cwiseProduct(jacobian_d);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(nlp.size());
    nlp.add_jacobian_transpose(Eigen::VectorXd::Zero(nlp.equalities()), weighted, expected);
    CHECK(sceto_test::relative_error(Eigen::VectorXd(product - without_weights), expected) <= 1e-10);
    // G^T W G d in one pass, with weights of either sign, skipping the zero ones.
    Eigen::VectorXd signed_weights(nlp.inequalities());
    for (Eigen::Index j = 0; j < signed_weights.size(); ++j) {
      signed_weights[j] = j % 3 == 0 ? 10.0 : j % 3 == 1 ? -4.0 : 0.0;
    }
    Eigen::VectorXd gram = Eigen::VectorXd::Constant(nlp.size(), 1.0);
    nlp.add_weighted_inequality_gram(signed_weights, d, gram);
    expected.setConstant(1.0);
    const Eigen::VectorXd weighted_product = signed_weights.cwiseProduct(jacobian_d);
    nlp.add_jacobian_transpose(Eigen::VectorXd::Zero(nlp.equalities()), weighted_product, expected);
    CHECK(sceto_test::relative_error(gram, expected) <= 1e-12);
}

// Single integrators, whose positions are their whole state, take the symmetric form of the
// ergodic term's Woodbury step; double integrators the general one.
TEST_CASE("the inequality Jacobian product and the Newton matrix product agree with their counterparts") {
  for (auto safety : {sceto::SafetyConstraint::dcbf, sceto::SafetyConstraint::distance}) {
    check_products(small_lab(safety, sceto::WorkspaceBound::constraint));
    check_products(small_lab<sceto::SingleIntegrator<2>>(safety, sceto::WorkspaceBound::constraint));
  }
}

TEST_CASE("a team's Newton matrix holds the pairwise rows' G^T W G") {
  for (auto safety : {sceto::SafetyConstraint::dcbf, sceto::SafetyConstraint::distance}) {
    check_products(small_team(safety, sceto::WorkspaceBound::constraint));
    check_products(small_team<sceto::SingleIntegrator<2>>(safety, sceto::WorkspaceBound::constraint));
  }
}

// A double integrator flies p_t + tau step - tau (1 - tau) bow within step t. Its segment rows
// must bound h along that path from below, and not loosely: by at most L |bow| / 2, which is
// what the convex bound can give up where the bow points away from the obstacle.
TEST_CASE("a double integrator's segment rows bound h along the parabola it flies") {
  const int T = 41;
  sceto::Problem<Model, Basis> problem(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                       sceto::TargetMeasure<Basis>::uniform(), T);
  problem.set_start(at<Model>(1.87, 1.2)).set_goal(at<Model>(1.87, 2.1));
  problem.set_safety(sceto::SafetyConstraint::dcbf, 0.3);
  problem.add_obstacle(sceto_test::cluttered_lab_obstacles()[12]);
  problem.add_obstacle(sceto::DiskBarrier<2>({2.4, 1.64}, 0.1, 0.05, "disk"));
  sceto::detail::TranscribedProblem<Model, Basis> nlp(problem);
  REQUIRE(nlp.inequalities() == 4 * (T - 1));  // the DCBF rows of both obstacles, then their segment rows
  // Half a lap around the disk (0.15 in radius with its buffer), 4 to 7 mm outside it,
  // on the side facing obs_12, under accelerations up to the bound of the paper's lab: on
  // every other step 6 away from the disk's centre, so that the path, lagging the chord, which
  // carries the step's acceleration, bows into the disk.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> acceleration(-6.0, 6.0), wobble(-0.01, 0.01);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(nlp.size());
  const auto angle = [&](double t) { return 0.5 * M_PI + M_PI * t / (T - 1); };
  for (int t = 0; t < T; ++t) {
    const double radius = 0.15 * (1.035 + wobble(rng));
    z.segment<2>(6 * t) << 2.4 + radius * std::cos(angle(t)), 1.64 + radius * std::sin(angle(t));
    if (t + 1 == T) continue;
    if (t % 2 == 0) {
      z.segment<2>(6 * t + 4) << 6.0 * std::cos(angle(t + 0.5)), 6.0 * std::sin(angle(t + 0.5));
    } else {
      z.segment<2>(6 * t + 4) << acceleration(rng), acceleration(rng);
    }
  }
  Eigen::VectorXd gradient(nlp.size()), eq(nlp.equalities()), in(nlp.inequalities());
  nlp.evaluate(z, gradient, eq, in);
  int above = 0, loose = 0, chord_clear_path_not = 0, missed = 0, near = 0;
  for (int k = 0; k < 2; ++k) {
    const auto& obstacle = problem.obstacles()[static_cast<std::size_t>(k)];
    for (int t = 0; t + 1 < T; ++t) {
      const Eigen::Vector2d from = z.segment<2>(6 * t), to = z.segment<2>(6 * (t + 1));
      const Eigen::Vector2d bow = problem.model().step_bow(z.segment<2>(6 * t + 4));
      double on_path = 1e9, on_chord = 1e9;
      for (int i = 0; i <= 4000; ++i) {
        const double s = i / 4000.0;
        const Eigen::Vector2d chord = (1.0 - s) * from + s * to;
        on_chord = std::min(on_chord, obstacle.value(chord));
        on_path = std::min(on_path, obstacle.value(Eigen::Vector2d(chord - s * (1.0 - s) * bow)));
      }
      const double bound = -in[2 * (T - 1) + k * (T - 1) + t];
      if (bound > on_path + 1e-12) ++above;
      if (on_path < 1.0) {
        ++near;
        if (bound < on_path - 0.5 * obstacle.lipschitz_constant() * bow.norm() - 1e-9) ++loose;
      }
      if (on_chord > 0.0 && on_path < 0.0) {
        ++chord_clear_path_not;
        if (!(bound < 0.0)) ++missed;
      }
    }
  }
  CHECK(above == 0);
  CHECK(loose == 0);
  CHECK(near >= 30);
  CHECK(chord_clear_path_not >= 10);  // steps a chord's check would pass
  CHECK(missed == 0);
}

// Two double integrators' offset p_i - p_j bows by the difference of their bows; the pair's
// segment rows bound h_ij = |p_i - p_j| / d - 1 along the two parabolas from below.
TEST_CASE("a double-integrator pair's segment rows bound the separation along their parabolas") {
  using Pair = sceto::Team<Model, 2>;
  const int T = 41;
  const double d = 0.3;
  sceto::Problem<Pair, Basis> problem(Pair(Model(0.1)), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                      sceto::TargetMeasure<Basis>::uniform(), T);
  problem.set_start(Pair::stack({at<Model>(1.3, 1.0), at<Model>(1.7, 1.31)}))
      .set_goal(Pair::stack({at<Model>(1.7, 1.0), at<Model>(1.3, 1.31)}))
      .set_separation(d);
  problem.set_safety(sceto::SafetyConstraint::dcbf, 0.3);
  sceto::detail::TranscribedProblem<Pair, Basis> nlp(problem);
  REQUIRE(nlp.inequalities() == 2 * (T - 1));  // the pair's DCBF rows, then its segment rows
  // Slowly head-on along x, 0.31 m apart in y give or take 6 mm, under random accelerations
  // along x and, on every other step, 6 away from each other across: the paths bow off the
  // chords towards each other.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> acceleration(-6.0, 6.0), wobble(-0.003, 0.003);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(nlp.size());
  const int block = 12;
  for (int t = 0; t < T; ++t) {
    const double x = 1.3 + 0.4 * t / (T - 1);
    z.segment<2>(block * t) << x, 1.0 + wobble(rng);
    z.segment<2>(block * t + 4) << 3.0 - x, 1.31 + wobble(rng);
    if (t + 1 == T) continue;
    const double across = t % 2 == 0 ? 6.0 : acceleration(rng);
    z.segment<4>(block * t + 8) << acceleration(rng), -across, acceleration(rng), across;
  }
  Eigen::VectorXd gradient(nlp.size()), eq(nlp.equalities()), in(nlp.inequalities());
  nlp.evaluate(z, gradient, eq, in);
  int above = 0, loose = 0, chord_clear_path_not = 0, missed = 0;
  for (int t = 0; t + 1 < T; ++t) {
    const Eigen::Vector2d from = z.segment<2>(block * t) - z.segment<2>(block * t + 4);
    const Eigen::Vector2d to = z.segment<2>(block * (t + 1)) - z.segment<2>(block * (t + 1) + 4);
    const Eigen::Vector2d bow =
        problem.model().robot().step_bow(z.segment<2>(block * t + 8)) - problem.model().robot().step_bow(z.segment<2>(block * t + 10));
    double lowest = 1e9, on_chords = 1e9;
    for (int i = 0; i <= 4000; ++i) {
      const double s = i / 4000.0;
      const Eigen::Vector2d chord = (1.0 - s) * from + s * to;
      on_chords = std::min(on_chords, chord.norm() / d - 1.0);
      lowest = std::min(lowest, (chord - s * (1.0 - s) * bow).norm() / d - 1.0);
    }
    const double bound = -in[(T - 1) + t];
    if (bound > lowest + 1e-12) ++above;
    if (bound < lowest - 0.5 * bow.norm() / d - 1e-9) ++loose;
    if (on_chords > 0.0 && lowest < 0.0) {
      ++chord_clear_path_not;
      if (!(bound < 0.0)) ++missed;
    }
  }
  CHECK(above == 0);
  CHECK(loose == 0);
  CHECK(chord_clear_path_not >= 2);  // steps a chord's check would pass
  CHECK(missed == 0);
}

TEST_CASE("a transcription without the Newton curvature evaluates the same and refuses the Newton matrix") {
  const LabProblem problem = small_lab(sceto::SafetyConstraint::dcbf, sceto::WorkspaceBound::penalty);
  sceto::detail::TranscribedProblem<Model, Basis> newton(problem);
  sceto::detail::TranscribedProblem<Model, Basis> first_order(problem, false);
  std::mt19937 rng(7);
  const Eigen::VectorXd z = sceto_test::random_vector(rng, newton.size(), -1.2, 3.8);
  Eigen::VectorXd gradient(newton.size()), eq(newton.equalities()), in(newton.inequalities());
  Eigen::VectorXd other_gradient(newton.size()), other_eq(newton.equalities()), other_in(newton.inequalities());
  CHECK(newton.evaluate(z, gradient, eq, in) == first_order.evaluate(z, other_gradient, other_eq, other_in));
  CHECK(gradient == other_gradient);
  CHECK(eq == other_eq);
  CHECK(in == other_in);
  const Eigen::VectorXd multipliers = Eigen::VectorXd::Constant(newton.inequalities(), 0.5);
  const Eigen::VectorXd w_eq = Eigen::VectorXd::Constant(newton.equalities(), 10.0);
  const Eigen::VectorXd w_in = Eigen::VectorXd::Constant(newton.inequalities(), 1.0);
  Eigen::VectorXd direction(newton.size());
  CHECK(newton.newton_direction(multipliers, w_eq, w_in, 1e-6, gradient, direction));
  CHECK_THROWS_AS(first_order.newton_direction(multipliers, w_eq, w_in, 1e-6, gradient, direction), std::logic_error);
}

// The solver evaluates each line-search trial with its derivatives and, when the line search
// fails, evaluates the point it stays at again: nothing of an evaluation may depend on the ones
// before it.
TEST_CASE("evaluating a point again after a trial elsewhere restores its Newton matrix") {
  // The workspace penalty's curvature depends on where the samples are: outside the workspace
  // at z, inside it at the trial point.
  const LabProblem problem = small_lab(sceto::SafetyConstraint::dcbf, sceto::WorkspaceBound::penalty);
  sceto::detail::TranscribedProblem<Model, Basis> tried(problem);
  sceto::detail::TranscribedProblem<Model, Basis> fresh(problem);
  std::mt19937 rng(11);
  const Eigen::VectorXd z = sceto_test::random_vector(rng, tried.size(), -1.5, 4.0);
  const Eigen::VectorXd trial = sceto_test::random_vector(rng, tried.size(), 0.5, 1.5);
  Eigen::VectorXd gradient(tried.size()), eq(tried.equalities()), in(tried.inequalities());
  tried.evaluate(z, gradient, eq, in);
  fresh.evaluate(z, gradient, eq, in);
  Eigen::VectorXd trial_gradient(tried.size()), trial_eq(tried.equalities()), trial_in(tried.inequalities());
  tried.evaluate(trial, trial_gradient, trial_eq, trial_in);
  Eigen::VectorXd again(tried.size()), again_eq(tried.equalities()), again_in(tried.inequalities());
  tried.evaluate(z, again, again_eq, again_in);
  CHECK(again == gradient);
  CHECK(again_eq == eq);
  CHECK(again_in == in);
  const Eigen::VectorXd multipliers = Eigen::VectorXd::Constant(tried.inequalities(), 0.5);
  const Eigen::VectorXd w_eq = Eigen::VectorXd::Constant(tried.equalities(), 10.0);
  const Eigen::VectorXd w_in = Eigen::VectorXd::Constant(tried.inequalities(), 1.0);
  Eigen::VectorXd after_trial(tried.size()), expected(tried.size());
  REQUIRE(tried.newton_direction(multipliers, w_eq, w_in, 1e-6, gradient, after_trial));
  REQUIRE(fresh.newton_direction(multipliers, w_eq, w_in, 1e-6, gradient, expected));
  CHECK(after_trial == expected);
}

TEST_CASE("the Newton matrix without penalty weights, less the curvature its projections drop, is the Lagrangian's Hessian") {
  for (auto safety : {sceto::SafetyConstraint::dcbf, sceto::SafetyConstraint::distance}) {
    for (auto bound : {sceto::WorkspaceBound::penalty, sceto::WorkspaceBound::constraint}) {
      // The segment rows' curvature is not in the matrix: they are left out here.
      LabProblem problem = small_lab(safety, bound);
      problem.set_segment_safety(false);
      sceto::detail::TranscribedProblem<Model, Basis> nlp(problem);
      CHECK(nlp.has_nonlinear_inequalities());
      std::mt19937 rng(13);
      const Eigen::VectorXd z = sceto_test::random_vector(rng, nlp.size(), -1.2, 3.8);
      // The last control is unused (the matrix holds an identity block for it) and left still.
      Eigen::VectorXd d = sceto_test::random_vector(rng, nlp.size(), -1.0, 1.0);
      d.tail<Model::control_dim>().setZero();
      const Eigen::VectorXd y_in = sceto_test::random_vector(rng, nlp.inequalities(), 0.0, 1.0);
      const Eigen::VectorXd no_eq = Eigen::VectorXd::Zero(nlp.equalities());
      Eigen::VectorXd gradient(nlp.size()), eq(nlp.equalities()), in(nlp.inequalities());
      // The gradient of f + y_in . g, differenced along d.
      const auto lagrangian_gradient = [&](const Eigen::VectorXd& p) {
        nlp.evaluate(p, gradient, eq, in);
        Eigen::VectorXd out = gradient;
        nlp.add_jacobian_transpose(no_eq, y_in, out);
        return out;
      };
      const double h = 1e-5;
      const Eigen::VectorXd numeric = (lagrangian_gradient(z + h * d) - lagrangian_gradient(z - h * d)) / (2.0 * h);

      nlp.evaluate(z, gradient, eq, in);
      // A small shift leaves the banded part indefinite with the barrier Hessians whole (every
      // block is then projected), a large one does not.
      for (const double delta : {1e-6, 1e4}) {
        Eigen::VectorXd direction(nlp.size()), product(nlp.size());
        REQUIRE(nlp.newton_direction(y_in, no_eq, Eigen::VectorXd::Zero(nlp.inequalities()), delta, gradient, direction));
        nlp.apply_newton_matrix(d, product);
        Eigen::VectorXd dropped = Eigen::VectorXd::Zero(nlp.size());
        nlp.subtract_dropped_curvature(d, dropped);
        // Something was dropped, so the check below is not that of the projected matrix.
        CHECK(dropped.cwiseAbs().maxCoeff() > 1e-3 * (product - delta * d).cwiseAbs().maxCoeff());
        const Eigen::VectorXd hessian_product = product - delta * d + dropped;
        INFO("safety " << static_cast<int>(safety) << ", workspace " << static_cast<int>(bound) << ", shift " << delta);
        CHECK(sceto_test::relative_error(hessian_product, numeric) <= 1e-6);
        // The dropped part is positive semidefinite.
        for (int k = 0; k < 20; ++k) {
          const Eigen::VectorXd v = sceto_test::random_vector(rng, nlp.size(), -1.0, 1.0);
          Eigen::VectorXd minus_nv = Eigen::VectorXd::Zero(nlp.size());
          nlp.subtract_dropped_curvature(v, minus_nv);
          CHECK(-v.dot(minus_nv) >= -1e-12 * v.squaredNorm());
        }
      }
    }
  }
}

TEST_CASE("the Newton matrix keeps the barrier Hessians whole where it is positive definite with them") {
  LabProblem problem = small_lab(sceto::SafetyConstraint::dcbf, sceto::WorkspaceBound::penalty);
  problem.set_segment_safety(false);
  sceto::detail::TranscribedProblem<Model, Basis> nlp(problem);
  std::mt19937 rng(17);
  const Eigen::VectorXd z = sceto_test::random_vector(rng, nlp.size(), -1.2, 3.8);
  Eigen::VectorXd d = sceto_test::random_vector(rng, nlp.size(), -1.0, 1.0);
  d.tail<Model::control_dim>().setZero();
  const Eigen::VectorXd y_in = sceto_test::random_vector(rng, nlp.inequalities(), 0.0, 1.0);
  const Eigen::VectorXd no_eq = Eigen::VectorXd::Zero(nlp.equalities());
  const Eigen::VectorXd no_weights = Eigen::VectorXd::Zero(nlp.inequalities());
  Eigen::VectorXd gradient(nlp.size()), eq(nlp.equalities()), in(nlp.inequalities()), direction(nlp.size());
  nlp.evaluate(z, gradient, eq, in);
  // d^T N d, N the curvature the last matrix lost to projections.
  const auto lost = [&] {
    Eigen::VectorXd minus_nd = Eigen::VectorXd::Zero(nlp.size());
    nlp.subtract_dropped_curvature(d, minus_nd);
    return -d.dot(minus_nd);
  };
  // Without multipliers only the ergodic metric's negative curvature is projected away.
  REQUIRE(nlp.newton_direction(Eigen::VectorXd::Zero(nlp.inequalities()), no_eq, no_weights, 1e-6, gradient, direction));
  const double ergodic_only = lost();
  CHECK(ergodic_only > 0.0);
  // With them and a small shift the banded part is indefinite, so every block is projected and
  // more is lost; a large shift keeps it positive definite with the barrier Hessians whole.
  REQUIRE(nlp.newton_direction(y_in, no_eq, no_weights, 1e-6, gradient, direction));
  CHECK(lost() > 1.01 * ergodic_only);
  REQUIRE(nlp.newton_direction(y_in, no_eq, no_weights, 1e4, gradient, direction));
  CHECK(lost() == Approx(ergodic_only).epsilon(1e-12));
}

TEST_CASE("a problem knows whether any inequality has curvature") {
  LabProblem open(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}), sceto::TargetMeasure<Basis>::uniform(), 12);
  open.set_start(Model::State(0.1, 0.0, 0.0, 0.0)).set_control_bound(6.0);
  open.set_workspace_bound(sceto::WorkspaceBound::constraint).set_safety(sceto::SafetyConstraint::dcbf, 0.3);
  CHECK_FALSE(sceto::detail::TranscribedProblem<Model, Basis>(open).has_nonlinear_inequalities());
  open.add_obstacle(sceto_test::cluttered_lab_obstacles().front());
  CHECK(sceto::detail::TranscribedProblem<Model, Basis>(open).has_nonlinear_inequalities());
  open.set_safety(sceto::SafetyConstraint::none, 0.3);
  CHECK_FALSE(sceto::detail::TranscribedProblem<Model, Basis>(open).has_nonlinear_inequalities());
  // A team's separations have curvature, with or without obstacles.
  TeamProblem team(TeamModel(Model(0.1)), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                   sceto::TargetMeasure<Basis>::uniform(), 10);
  team.set_start(TeamModel::State::LinSpaced(0.0, 1.0)).set_safety(sceto::SafetyConstraint::dcbf, 0.3);
  CHECK_FALSE(sceto::detail::TranscribedProblem<TeamModel, Basis>(team).has_nonlinear_inequalities());
  team.set_separation(0.1);
  CHECK(sceto::detail::TranscribedProblem<TeamModel, Basis>(team).has_nonlinear_inequalities());
}
