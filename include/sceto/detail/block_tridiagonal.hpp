#pragma once

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace sceto::detail {

// Cholesky factorisation of a symmetric positive definite block-tridiagonal matrix with
// blocks of compile-time size B: diagonal blocks D_t and sub-diagonal blocks S_t = A(t+1, t).
// This is the time-banded part of the transcribed problem's Hessian: every cost term and
// constraint couples at most two consecutive time steps. Factorisation and solves cost
// O(T B^3) and allocate nothing after resize().
template <int B>
class BlockTridiagonal {
 public:
  using Block = Eigen::Matrix<double, B, B>;
  using Vector = Eigen::Matrix<double, B, 1>;

  void resize(int blocks) {
    diagonal.resize(blocks);
    sub_diagonal.resize(blocks > 0 ? blocks - 1 : 0);
    factors_.resize(blocks);
    inverse_pivots_.resize(blocks);
    couplings_.resize(blocks > 0 ? blocks - 1 : 0);
    if constexpr (B <= small_block) coupling_transposes_.resize(couplings_.size());
  }

  int blocks() const { return static_cast<int>(diagonal.size()); }

  void set_zero() {
    for (auto& d : diagonal) d.setZero();
    for (auto& s : sub_diagonal) s.setZero();
  }

  // Factorises in place of the stored factors; false when a pivot block is not positive
  // definite (the caller then regularises and tries again).
  bool factorize() {
    Block pivot = diagonal[0];
    for (int t = 0; t < blocks(); ++t) {
      Eigen::LLT<Block> llt(pivot);
      if (llt.info() != Eigen::Success) return false;
      factors_[t] = llt.matrixL();
      inverse_pivots_[t] = factors_[t].diagonal().cwiseInverse();
      if (t + 1 < blocks()) {
        // M_t = S_t L_t^-T, then the next pivot D_{t+1} - M_t M_t^T.
        couplings_[t] = factors_[t].template triangularView<Eigen::Lower>().solve(sub_diagonal[t].transpose()).transpose();
        if constexpr (B <= small_block) coupling_transposes_[t] = couplings_[t].transpose();
        pivot = diagonal[t + 1] - couplings_[t] * couplings_[t].transpose();
      }
    }
    return true;
  }

  // out = A x, with the stored blocks (factorize() keeps them).
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
    const int n = blocks();
    for (int t = 0; t < n; ++t) {
      auto row = out.template segment<B>(t * B);
      row.noalias() = diagonal[t] * x.template segment<B>(t * B);
      if (t > 0) row.noalias() += sub_diagonal[t - 1] * x.template segment<B>((t - 1) * B);
      if (t + 1 < n) row.noalias() += sub_diagonal[t].transpose() * x.template segment<B>((t + 1) * B);
    }
  }

  // Solves A X = R in place for R with blocks() * B rows and any number of columns.
  template <class Derived>
  void solve_in_place(Eigen::MatrixBase<Derived>& rhs) const {
    const int n = blocks();
    if constexpr (Derived::ColsAtCompileTime == 1) {
      // A single column (every conjugate-gradient iteration) runs on fixed-size copies with
      // the substitutions written out: Eigen's triangular solve of a 4-vector costs several
      // times the arithmetic.
      Vector x;
      for (int t = 0; t < n; ++t) {
        x = rhs.template segment<B>(t * B);
        if (t > 0) x.noalias() -= couplings_[t - 1] * rhs.template segment<B>((t - 1) * B);
        for (int i = 0; i < B; ++i) {
          double sum = x[i];
          for (int k = 0; k < i; ++k) sum -= factors_[t](i, k) * x[k];
          x[i] = sum * inverse_pivots_[t][i];
        }
        rhs.template segment<B>(t * B) = x;
      }
      for (int t = n - 1; t >= 0; --t) {
        x = rhs.template segment<B>(t * B);
        if (t + 1 < n) x.noalias() -= couplings_[t].transpose() * rhs.template segment<B>((t + 1) * B);
        for (int i = B - 1; i >= 0; --i) {
          double sum = x[i];
          for (int k = i + 1; k < B; ++k) sum -= factors_[t](k, i) * x[k];
          x[i] = sum * inverse_pivots_[t][i];
        }
        rhs.template segment<B>(t * B) = x;
      }
      return;
    }
    for (int t = 0; t < n; ++t) {
      auto block = rhs.template middleRows<B>(t * B);
      if (t > 0) block.noalias() -= couplings_[t - 1] * rhs.template middleRows<B>((t - 1) * B);
      factors_[t].template triangularView<Eigen::Lower>().solveInPlace(block);
    }
    for (int t = n - 1; t >= 0; --t) {
      auto block = rhs.template middleRows<B>(t * B);
      if (t + 1 < n) {
        if constexpr (B <= small_block) {
          block.noalias() -= coupling_transposes_[t] * rhs.template middleRows<B>((t + 1) * B);
        } else {
          block.noalias() -= couplings_[t].transpose() * rhs.template middleRows<B>((t + 1) * B);
        }
      }
      factors_[t].transpose().template triangularView<Eigen::Upper>().solveInPlace(block);
    }
  }

  std::vector<Block> diagonal;
  std::vector<Block> sub_diagonal;

 private:
  std::vector<Block> factors_;
  std::vector<Vector> inverse_pivots_;  // 1 / diag(L_t)
  // Up to this block size the backward sweep multiplies by a stored copy of M_t^T: with a
  // transposed view of a 4 x 4 block, Eigen's product ran as an unvectorised coefficient loop
  // over the many columns of the solver's low-rank factor. For 32 x 32 blocks the view was the
  // faster of the two (the team benchmarks), and 16 x 16 showed no difference.
  static constexpr int small_block = 8;
  std::vector<Block> couplings_;
  std::vector<Block> coupling_transposes_;  // M_t^T, for blocks up to small_block
};

}  // namespace sceto::detail
