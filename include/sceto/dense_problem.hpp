#pragma once

#include <functional>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <sceto/detail/augmented_lagrangian.hpp>
#include <sceto/detail/validation.hpp>
#include <sceto/solver_settings.hpp>

namespace sceto {

// A small dense nonlinear program for the same augmented-Lagrangian solver:
//   minimise f(x)  subject to  c(x) = 0,  g(x) <= 0,
// given by callbacks. Each fills its Jacobian (or Hessian) only when the pointer is non-null;
// the Hessian of f may be a positive semidefinite approximation.
struct DenseProblem {
  int variables = 0;
  int equalities = 0;
  int inequalities = 0;
  std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian)> objective;
  std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& values, Eigen::MatrixXd* jacobian)> equality;
  std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& values, Eigen::MatrixXd* jacobian)> inequality;
};

struct DenseResult {
  SolverReport report;
  Eigen::VectorXd x;
  Eigen::VectorXd equality_multipliers;
  Eigen::VectorXd inequality_multipliers;
};

namespace detail {

// The solver's vectors live in its arena; the callbacks take plain vectors, which these copies
// are, sized once.
class DenseNlp {
  using ConstVector = Eigen::Ref<const Eigen::VectorXd>;
  using VectorRef = Eigen::Ref<Eigen::VectorXd>;

 public:
  explicit DenseNlp(const DenseProblem& problem) : problem_(problem), factor_(problem.variables) {
    hessian_.resize(problem.variables, problem.variables);
    eq_jacobian_.resize(problem.equalities, problem.variables);
    in_jacobian_.resize(problem.inequalities, problem.variables);
    weighted_product_.resize(problem.inequalities);
    x_.resize(problem.variables);
    gradient_.resize(problem.variables);
    eq_.resize(problem.equalities);
    in_.resize(problem.inequalities);
  }

  Eigen::Index size() const { return problem_.variables; }
  Eigen::Index equalities() const { return problem_.equalities; }
  Eigen::Index inequalities() const { return problem_.inequalities; }

  // Throws std::invalid_argument when a callback returns an output of another size than the
  // problem's counts give, which the solver's products would otherwise run past.
  double evaluate(const ConstVector& z, VectorRef gradient, VectorRef eq, VectorRef in) {
    const Eigen::Index n = problem_.variables;
    x_ = z;
    const double f = problem_.objective(x_, &gradient_, &hessian_);
    check_size("objective", "gradient", gradient_.size(), n);
    check_size("objective", "Hessian", hessian_, n, n);
    gradient = gradient_;
    if (problem_.equalities) {
      problem_.equality(x_, eq_, &eq_jacobian_);
      check_size("equality", "values", eq_.size(), problem_.equalities);
      check_size("equality", "Jacobian", eq_jacobian_, problem_.equalities, n);
      eq = eq_;
    }
    if (problem_.inequalities) {
      problem_.inequality(x_, in_, &in_jacobian_);
      check_size("inequality", "values", in_.size(), problem_.inequalities);
      check_size("inequality", "Jacobian", in_jacobian_, problem_.inequalities, n);
      in = in_;
    }
    return f;
  }

  void add_jacobian_transpose(const ConstVector& y_eq, const ConstVector& y_in, VectorRef out) const {
    if (problem_.equalities) out.noalias() += eq_jacobian_.transpose() * y_eq;
    if (problem_.inequalities) out.noalias() += in_jacobian_.transpose() * y_in;
  }

  void add_inequality_jacobian_product(const ConstVector& d, VectorRef out) const {
    if (problem_.inequalities) out.noalias() += in_jacobian_ * d;
  }

  void add_weighted_inequality_gram(const ConstVector& w, const ConstVector& d, VectorRef out) {
    if (!problem_.inequalities) return;
    weighted_product_.noalias() = in_jacobian_ * d;
    weighted_product_.array() *= w.array();
    out.noalias() += in_jacobian_.transpose() * weighted_product_;
  }

  void apply_newton_matrix(const ConstVector& d, VectorRef out) const { out.noalias() = matrix_ * d; }

  // The objective's Hessian stands for the whole Lagrangian's: constraint curvature is left out.
  bool newton_direction(const ConstVector& /*y_in*/, const ConstVector& w_eq, const ConstVector& w_in, double delta,
                        const ConstVector& rhs, VectorRef direction) {
    matrix_ = hessian_;
    if (problem_.equalities) matrix_.noalias() += eq_jacobian_.transpose() * w_eq.asDiagonal() * eq_jacobian_;
    if (problem_.inequalities) matrix_.noalias() += in_jacobian_.transpose() * w_in.asDiagonal() * in_jacobian_;
    matrix_.diagonal().array() += delta;
    factor_.compute(matrix_);
    if (factor_.info() != Eigen::Success) return false;
    solve_newton(rhs, direction);
    return true;
  }

  void solve_newton(const ConstVector& rhs, VectorRef direction) const { direction = factor_.solve(rhs); }

  // Nothing is dropped: the matrix holds the objective's Hessian as given.
  void subtract_dropped_curvature(const ConstVector& /*d*/, VectorRef /*out*/) const {}

  // Whether the callbacks' inequalities are linear is not known, so they count as nonlinear.
  bool has_nonlinear_inequalities() const { return problem_.inequalities > 0; }

 private:
  static void check_size(const char* callback, const char* output, Eigen::Index size, Eigen::Index expected) {
    if (size == expected) return;
    throw_invalid("solve", std::string("the ") + callback + " callback gave its " + output + " the size " +
                               std::to_string(size) + ", expected " + std::to_string(expected));
  }
  static void check_size(const char* callback, const char* output, const Eigen::MatrixXd& matrix, Eigen::Index rows,
                         Eigen::Index cols) {
    if (matrix.rows() == rows && matrix.cols() == cols) return;
    throw_invalid("solve", std::string("the ") + callback + " callback gave its " + output + " the size " +
                               std::to_string(matrix.rows()) + " x " + std::to_string(matrix.cols()) + ", expected " +
                               std::to_string(rows) + " x " + std::to_string(cols));
  }

  const DenseProblem& problem_;
  Eigen::MatrixXd hessian_, matrix_, eq_jacobian_, in_jacobian_;
  Eigen::LLT<Eigen::MatrixXd> factor_;
  Eigen::VectorXd weighted_product_;
  Eigen::VectorXd x_, gradient_, eq_, in_;  // what the callbacks read and write
};

}  // namespace detail

// Solves from initial_guess. A progress callback, if given, sees the solve as a Solver's does
// (SolverProgress, with ergodic_metric 0: a dense problem has none) and may stop it.
inline DenseResult solve(const DenseProblem& problem, const Eigen::VectorXd& initial_guess,
                         const SolverSettings& settings = {}, ProgressCallback progress = {}) {
  if (problem.variables < 1 || problem.equalities < 0 || problem.inequalities < 0) {
    detail::throw_invalid("solve", "a dense problem needs at least one variable and non-negative constraint counts");
  }
  if (initial_guess.size() != problem.variables) {
    detail::throw_invalid("solve", "the initial guess has " + std::to_string(initial_guess.size()) +
                                       " entries for " + std::to_string(problem.variables) + " variables");
  }
  if (!problem.objective || (problem.equalities && !problem.equality) || (problem.inequalities && !problem.inequality)) {
    detail::throw_invalid("solve", "a dense problem needs its objective and constraint callbacks");
  }
  detail::require_finite(initial_guess, "solve", "initial guess");
  detail::DenseNlp nlp(problem);
  detail::AugmentedLagrangian<detail::DenseNlp> solver(nlp, settings);
  solver.set_progress_callback(std::move(progress));
  DenseResult result;
  result.x = initial_guess;
  result.report = solver.solve(result.x);
  result.equality_multipliers = solver.equality_multipliers();
  result.inequality_multipliers = solver.inequality_multipliers();
  return result;
}

}  // namespace sceto
