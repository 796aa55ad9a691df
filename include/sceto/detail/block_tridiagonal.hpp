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
    if constexpr (B <= small_block) {
      // Small blocks (one robot's, or two single integrators') as row operations: each is one
      // vectorised pass over a row of the many columns (row-major in the solver), where Eigen's
      // general products and triangular solves spent more on packing and blocking than on the
      // arithmetic.
      for (int t = 0; t < n; ++t) {
        for (int i = 0; i < B; ++i) {
          auto row = rhs.row(t * B + i);
          if (t > 0) {
            for (int k = 0; k < B; ++k) row -= couplings_[t - 1](i, k) * rhs.row((t - 1) * B + k);
          }
          for (int k = 0; k < i; ++k) row -= factors_[t](i, k) * rhs.row(t * B + k);
          row *= inverse_pivots_[t][i];
        }
      }
      for (int t = n - 1; t >= 0; --t) {
        for (int i = B - 1; i >= 0; --i) {
          auto row = rhs.row(t * B + i);
          if (t + 1 < n) {
            for (int k = 0; k < B; ++k) row -= couplings_[t](k, i) * rhs.row((t + 1) * B + k);
          }
          for (int k = i + 1; k < B; ++k) row -= factors_[t](k, i) * rhs.row(t * B + k);
          row *= inverse_pivots_[t][i];
        }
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
      if (t + 1 < n) block.noalias() -= couplings_[t].transpose() * rhs.template middleRows<B>((t + 1) * B);
      factors_[t].transpose().template triangularView<Eigen::Upper>().solveInPlace(block);
    }
  }

  std::vector<Block> diagonal;
  std::vector<Block> sub_diagonal;

 private:
  std::vector<Block> factors_;
  std::vector<Vector> inverse_pivots_;  // 1 / diag(L_t)
  // Up to this block size solves with many columns run as row operations.
  static constexpr int small_block = 8;
  std::vector<Block> couplings_;
};

}  // namespace sceto::detail
