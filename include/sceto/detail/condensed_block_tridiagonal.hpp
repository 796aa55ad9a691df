#pragma once

#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include <sceto/detail/block_tridiagonal.hpp>

namespace sceto::detail {

// A symmetric positive definite block-tridiagonal matrix over stages v_t = [x_t; u_t] of N
// states and M controls whose coupling between consecutive stages reaches the next stage's
// states only: in every sub-diagonal block S_t = A(t+1, t) the rows of u_{t+1} are zero. That
// is the direct transcription's Newton matrix, where u_t enters its own cost and bounds and
// the dynamics of step t alone. Eliminating each u_t (its block D_uu is positive definite when
// A is) leaves a block-tridiagonal matrix K over the states alone, with N x N blocks, as a
// Riccati recursion condenses an optimal control problem:
//   K_tt      = D_xx,t - D_ux,t^T G_t - S_xu,t-1 H_t-1,   G_t = D_uu,t^-1 D_ux,t,
//   K_t+1,t   = S_xx,t - S_xu,t G_t,                       H_t = D_uu,t^-1 S_xu,t^T,
// with S_xx, S_xu the state and control columns of S_t's state rows. A right-hand side that is
// zero on the controls (the ergodic term's Woodbury columns live on the positions) is then
// solved by K alone, at N^2 where the joint stage costs (N + M)^2 per column and stage.
template <int N, int M>
class CondensedBlockTridiagonal {
 public:
  static constexpr int B = N + M;
  using Block = Eigen::Matrix<double, B, B>;

  void resize(int blocks) {
    diagonal.resize(blocks);
    sub_diagonal.resize(blocks > 0 ? blocks - 1 : 0);
    control_factors_.resize(blocks);
    control_inverse_pivots_.resize(blocks);
    diagonal_controls_.resize(blocks);
    from_states_.resize(blocks);
    to_next_states_.resize(blocks > 0 ? blocks - 1 : 0);
    states_.resize(blocks);
    condensed_.resize(static_cast<Eigen::Index>(blocks) * N);
  }

  int blocks() const { return static_cast<int>(diagonal.size()); }

  void set_zero() {
    for (auto& d : diagonal) d.setZero();
    for (auto& s : sub_diagonal) s.setZero();
  }

  // Factorises the controls' blocks and the condensed matrix; false when one of them is not
  // positive definite, that is when A is not (the caller then regularises and tries again).
  // Throws std::logic_error on a sub-diagonal block that couples the next stage's controls.
  bool factorize() {
    const int n = blocks();
    for (int t = 0; t + 1 < n; ++t) {
      // A sum of magnitudes (vectorised, where a coefficient-wise test ran scalar) is zero only
      // when every coefficient is; a NaN counts as a coupling.
      if (sub_diagonal[t].template bottomRows<M>().cwiseAbs().sum() != 0.0) {
        throw std::logic_error("CondensedBlockTridiagonal: a sub-diagonal block couples the next stage's controls");
      }
    }
    for (int t = 0; t < n; ++t) states_.diagonal[t] = diagonal[t].template topLeftCorner<N, N>();
    for (int t = 0; t + 1 < n; ++t) states_.sub_diagonal[t] = sub_diagonal[t].template topLeftCorner<N, N>();
    for (int t = 0; t < n; ++t) {
      // With D_uu = L_u L_u^T, W_t = L_u^-1 D_ux and Z_t = L_u^-1 S_xu^T give G_t = L_u^-T W_t,
      // H_t = L_u^-T Z_t and the condensed blocks' terms W^T W, Z^T W and Z^T Z. W and Z are
      // kept transposed, so that their substitution runs over whole (contiguous) columns.
      if (!factorize_controls(t)) return false;
      StateControlBlock& w = from_states_[t];
      w = diagonal[t].template bottomLeftCorner<M, N>().transpose();
      right_substitute_controls(t, w);
      states_.diagonal[t].noalias() -= w.lazyProduct(w.transpose());
      if (t + 1 < n) {
        StateControlBlock& z = to_next_states_[t];
        z = sub_diagonal[t].template topRightCorner<N, M>();
        right_substitute_controls(t, z);
        states_.sub_diagonal[t].noalias() -= z.lazyProduct(w.transpose());
        states_.diagonal[t + 1].noalias() -= z.lazyProduct(z.transpose());
      }
    }
    return states_.factorize();
  }

  // out = A x, with the stored blocks (factorize() keeps them).
  void multiply(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const {
    block_tridiagonal_product(diagonal, sub_diagonal, x, out);
  }

  // Solves A v = r in place for one right-hand side of blocks() * (N + M) rows: condense the
  // controls' part into the states', solve K, then recover each u_t from its row,
  //   u_t = D_uu,t^-1 r_u,t - G_t x_t - H_t x_t+1.
  void solve_in_place(Eigen::Ref<Eigen::VectorXd> rhs) {
    solve_in_place(rhs, [](Eigen::VectorXd&) {});
  }

  // The same for A + U U^T with U zero on the controls, K = L L^T and between(w) replacing w,
  // the states' forward substitution L^-1 r, by (I + V V^T)^-1 w for V = L^-1 U: the states'
  // block of the update is L (I + V V^T) L^T, and the controls condense as they do for A.
  template <class Between>
  void solve_in_place(Eigen::Ref<Eigen::VectorXd> rhs, const Between& between) {
    const int n = blocks();
    // The controls' rows become q_t = L_u^-1 r_u,t; the states' right-hand side is then
    // r_x,t - G_t^T r_u,t - H_t-1^T r_u,t-1 = r_x,t - W_t^T q_t - Z_t-1^T q_t-1.
    for (int t = 0; t < n; ++t) {
      Control control = rhs.template segment<M>(t * B + N);
      if (diagonal_controls_[t]) {
        control.array() *= control_inverse_pivots_[t].array();
      } else {
        fixed_size_forward_substitute(control_factors_[t], control_inverse_pivots_[t], control);
      }
      rhs.template segment<M>(t * B + N) = control;
      auto state = condensed_.template segment<N>(t * N);
      state = rhs.template segment<N>(t * B);
      state.noalias() -= from_states_[t].lazyProduct(control);
      if (t > 0) state.noalias() -= to_next_states_[t - 1].lazyProduct(rhs.template segment<M>((t - 1) * B + N));
    }
    states_.forward_substitute_in_place(condensed_);
    between(condensed_);
    states_.back_substitute_in_place(condensed_);
    for (int t = 0; t < n; ++t) rhs.template segment<N>(t * B) = condensed_.template segment<N>(t * N);
    recover_controls(rhs, false);
  }

  // V = L^-1 R, K = L L^T, for row-major R of blocks() * N rows (the states'), any number of
  // columns, into V of R's shape.
  template <class Source, class Derived>
  void forward_substitute_states(const Eigen::MatrixBase<Source>& rhs, Eigen::MatrixBase<Derived>& out) const {
    states_.forward_substitute(rhs, out);
  }

  // Solves K X = R in place for R of blocks() * N rows, the states' rows of A's right-hand
  // side, any number of columns: X is then the states' rows of A^-1 [R; 0], zero on the
  // controls.
  template <class Derived>
  void solve_states_in_place(Eigen::MatrixBase<Derived>& rhs) const {
    states_.solve_in_place(rhs);
  }

  // Given in v's state rows the states of A^-1 r for an r that is zero on the controls, writes
  // the controls of that solution into v's control rows.
  void controls_from_states(Eigen::Ref<Eigen::VectorXd> v) const { recover_controls(v, true); }

  std::vector<Block> diagonal;
  std::vector<Block> sub_diagonal;

 private:
  using Control = Eigen::Matrix<double, M, 1>;
  using StateControlBlock = Eigen::Matrix<double, N, M>;  // a coupling transposed, W_t^T or Z_t^T
  std::vector<Eigen::Matrix<double, M, M>> control_factors_;  // L_u,t
  std::vector<Control> control_inverse_pivots_;             // 1 / diag(L_u,t)
  std::vector<char> diagonal_controls_;                     // whether D_uu,t is diagonal
  std::vector<StateControlBlock> from_states_;              // W_t^T
  std::vector<StateControlBlock> to_next_states_;           // Z_t^T
  BlockTridiagonal<N> states_;                              // K, factorised
  Eigen::VectorXd condensed_;

  // L_u,t; where D_uu,t is diagonal (a single integrator's, with a diagonal control weight and
  // box bounds) the factor is its square roots, and the substitutions are products with their
  // inverses: the same numbers the general loops give, without their products by zeros.
  bool factorize_controls(int t) {
    const auto controls = diagonal[t].template bottomRightCorner<M, M>();
    bool diagonal_block = true;
    for (int j = 0; j < M && diagonal_block; ++j) {
      for (int i = j + 1; i < M && diagonal_block; ++i) diagonal_block = controls(i, j) == 0.0;
    }
    diagonal_controls_[t] = diagonal_block;
    if (!diagonal_block) return fixed_size_cholesky(controls, control_factors_[t], control_inverse_pivots_[t]);
    const Control pivots = controls.diagonal();
    if (!((pivots.array() > 0.0).all() && pivots.allFinite())) return false;
    control_factors_[t] = pivots.cwiseSqrt().asDiagonal();
    control_inverse_pivots_[t] = control_factors_[t].diagonal().cwiseInverse();
    return true;
  }

  // x = x L_u,t^-T for x with M columns.
  void right_substitute_controls(int t, StateControlBlock& x) const {
    if (diagonal_controls_[t]) {
      x.array().rowwise() *= control_inverse_pivots_[t].transpose().array();
    } else {
      fixed_size_right_substitute_transposed(control_factors_[t], control_inverse_pivots_[t], x);
    }
  }

  // v's control rows, holding q_t = L_u^-1 r_u (or nothing, when replace), become
  // L_u^-T (q_t - W_t x_t - Z_t x_t+1) = D_uu^-1 r_u - G_t x_t - H_t x_t+1.
  void recover_controls(Eigen::Ref<Eigen::VectorXd> v, bool replace) const {
    const int n = blocks();
    for (int t = 0; t < n; ++t) {
      Control control = replace ? Control::Zero() : Control(v.template segment<M>(t * B + N));
      control.noalias() -= from_states_[t].transpose().lazyProduct(v.template segment<N>(t * B));
      if (t + 1 < n) control.noalias() -= to_next_states_[t].transpose().lazyProduct(v.template segment<N>((t + 1) * B));
      if (diagonal_controls_[t]) {
        control.array() *= control_inverse_pivots_[t].array();
      } else {
        fixed_size_back_substitute(control_factors_[t], control_inverse_pivots_[t], control);
      }
      v.template segment<M>(t * B + N) = control;
    }
  }
};

}  // namespace sceto::detail
