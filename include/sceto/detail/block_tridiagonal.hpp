#pragma once

#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

namespace sceto::detail {

// out = A x for the symmetric block-tridiagonal A of these diagonal and sub-diagonal blocks.
template <int B>
void block_tridiagonal_product(const std::vector<Eigen::Matrix<double, B, B>>& diagonal,
                               const std::vector<Eigen::Matrix<double, B, B>>& sub_diagonal,
                               const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) {
  const int n = static_cast<int>(diagonal.size());
  for (int t = 0; t < n; ++t) {
    auto row = out.template segment<B>(t * B);
    row.noalias() = diagonal[t].lazyProduct(x.template segment<B>(t * B));
    if (t > 0) row.noalias() += sub_diagonal[t - 1].lazyProduct(x.template segment<B>((t - 1) * B));
    if (t + 1 < n) row.noalias() += sub_diagonal[t].transpose().lazyProduct(x.template segment<B>((t + 1) * B));
  }
}

// The lower Cholesky factor of a symmetric B x B matrix a (its upper triangle is not read) and
// the inverses of the factor's diagonal; false when a is not numerically positive definite.
// Written out for the time steps' small fixed-size blocks, where Eigen's LLT and triangular
// solves dispatch to kernels built for large matrices.
template <int B, class Derived>
bool fixed_size_cholesky(const Eigen::MatrixBase<Derived>& a, Eigen::Matrix<double, B, B>& factor,
                         Eigen::Matrix<double, B, 1>& inverse_diagonal) {
  factor.setZero();
  for (int j = 0; j < B; ++j) {
    double pivot = a(j, j);
    for (int k = 0; k < j; ++k) pivot -= factor(j, k) * factor(j, k);
    if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
    factor(j, j) = std::sqrt(pivot);
    inverse_diagonal[j] = 1.0 / factor(j, j);
    for (int i = j + 1; i < B; ++i) {
      double sum = a(i, j);
      for (int k = 0; k < j; ++k) sum -= factor(i, k) * factor(j, k);
      factor(i, j) = sum * inverse_diagonal[j];
    }
  }
  return true;
}

// x = L^-1 x and x = L^-T x, column by column, for the factor L and the inverses of its diagonal
// that fixed_size_cholesky() leaves.
template <int B, class Derived>
void fixed_size_forward_substitute(const Eigen::Matrix<double, B, B>& factor,
                                   const Eigen::Matrix<double, B, 1>& inverse_diagonal, Eigen::MatrixBase<Derived>& x) {
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    for (int i = 0; i < B; ++i) {
      double sum = x(i, c);
      for (int k = 0; k < i; ++k) sum -= factor(i, k) * x(k, c);
      x(i, c) = sum * inverse_diagonal[i];
    }
  }
}
// x = x L^-T for x with B columns: L^-1 x^T, transposed. Each column of the result takes whole
// columns of x, contiguous and vectorised, where the column-by-column form runs scalar.
template <int B, class Derived>
void fixed_size_right_substitute_transposed(const Eigen::Matrix<double, B, B>& factor,
                                            const Eigen::Matrix<double, B, 1>& inverse_diagonal,
                                            Eigen::MatrixBase<Derived>& x) {
  for (int i = 0; i < B; ++i) {
    for (int k = 0; k < i; ++k) x.col(i) -= factor(i, k) * x.col(k);
    x.col(i) *= inverse_diagonal[i];
  }
}
template <int B, class Derived>
void fixed_size_back_substitute(const Eigen::Matrix<double, B, B>& factor,
                                const Eigen::Matrix<double, B, 1>& inverse_diagonal, Eigen::MatrixBase<Derived>& x) {
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    for (int i = B - 1; i >= 0; --i) {
      double sum = x(i, c);
      for (int k = i + 1; k < B; ++k) sum -= factor(k, i) * x(k, c);
      x(i, c) = sum * inverse_diagonal[i];
    }
  }
}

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
      if (!fixed_size_cholesky(pivot, factors_[t], inverse_pivots_[t])) return false;
      if (t + 1 < blocks()) {
        // M_t = S_t L_t^-T, column by column of M_t L_t^T = S_t, then the next pivot
        // D_{t+1} - M_t M_t^T.
        Block& coupling = couplings_[t];
        for (int j = 0; j < B; ++j) {
          Vector column = sub_diagonal[t].col(j);
          for (int k = 0; k < j; ++k) column -= factors_[t](j, k) * coupling.col(k);
          coupling.col(j) = column * inverse_pivots_[t][j];
        }
        pivot = diagonal[t + 1];
        pivot.noalias() -= coupling.lazyProduct(coupling.transpose());
      }
    }
    return true;
  }

  // out = A x, with the stored blocks (factorize() keeps them).
  void multiply(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const {
    block_tridiagonal_product(diagonal, sub_diagonal, x, out);
  }

  // Solves A X = R in place for R with blocks() * B rows and any number of columns.
  template <class Derived>
  void solve_in_place(Eigen::MatrixBase<Derived>& rhs) const {
    substitute_in_place<true>(rhs);
    substitute_in_place<false>(rhs);
  }

  // The two halves of solve_in_place() with A = L L^T: Y = L^-1 R, and X = L^-T Y. A symmetric
  // low-rank update U U^T of A needs only L^-1 U (its capacitance is I + (L^-1 U)^T L^-1 U).
  template <class Derived>
  void forward_substitute_in_place(Eigen::MatrixBase<Derived>& rhs) const {
    substitute_in_place<true>(rhs);
  }
  // out = L^-1 rhs for row-major rhs and out of the same shape: the substitution reads each
  // block of rhs once, where a copy into out and a substitution in place would pass over it twice.
  template <class Source, class Derived>
  void forward_substitute(const Eigen::MatrixBase<Source>& rhs, Eigen::MatrixBase<Derived>& out) const {
    static_assert(Source::IsRowMajor && Derived::IsRowMajor && (Source::Flags & Derived::Flags & Eigen::DirectAccessBit),
                  "forward_substitute() takes row-major matrices with direct access");
    if (out.rows() != rhs.rows() || out.cols() != rhs.cols()) {
      throw std::invalid_argument("BlockTridiagonal::forward_substitute: out must have the right-hand side's shape");
    }
    if (rhs.size() == 0) return;
    const double* source = rhs.derived().data();
    double* data = out.derived().data();
    const Eigen::Index source_stride = rhs.outerStride(), stride = out.outerStride(), columns = rhs.cols();
    for (int t = 0; t < blocks(); ++t) {
      substitute_block<true>(t, source + static_cast<Eigen::Index>(t) * B * source_stride, source_stride,
                             data + static_cast<Eigen::Index>(t) * B * stride, stride, columns);
    }
  }
  template <class Derived>
  void back_substitute_in_place(Eigen::MatrixBase<Derived>& rhs) const {
    substitute_in_place<false>(rhs);
  }

  std::vector<Block> diagonal;
  std::vector<Block> sub_diagonal;

 private:
  std::vector<Block> factors_;
  std::vector<Vector> inverse_pivots_;  // 1 / diag(L_t)
  std::vector<Block> couplings_;

  // The forward (L Y = R) or the back (L^T X = Y) substitution over every block.
  template <bool forward, class Derived>
  void substitute_in_place(Eigen::MatrixBase<Derived>& rhs) const {
    const int n = blocks();
    if constexpr (Derived::ColsAtCompileTime == 1) {
      // A single column (every conjugate-gradient iteration) runs on fixed-size copies with
      // the substitutions written out: Eigen's triangular solve of a 4-vector costs several
      // times the arithmetic.
      Vector x;
      if constexpr (forward) {
        for (int t = 0; t < n; ++t) {
          x = rhs.template segment<B>(t * B);
          if (t > 0) x.noalias() -= couplings_[t - 1].lazyProduct(rhs.template segment<B>((t - 1) * B));
          fixed_size_forward_substitute(factors_[t], inverse_pivots_[t], x);
          rhs.template segment<B>(t * B) = x;
        }
      } else {
        for (int t = n - 1; t >= 0; --t) {
          x = rhs.template segment<B>(t * B);
          if (t + 1 < n) x.noalias() -= couplings_[t].transpose().lazyProduct(rhs.template segment<B>((t + 1) * B));
          fixed_size_back_substitute(factors_[t], inverse_pivots_[t], x);
          rhs.template segment<B>(t * B) = x;
        }
      }
    } else if constexpr (Derived::IsRowMajor && (Derived::Flags & Eigen::DirectAccessBit)) {
      // Row-major columns (the solver's low-rank factor) in register tiles of four rows by
      // eight columns: each coefficient of the factors is read once per tile and applied to a
      // run of columns, where Eigen's general products and triangular solves spent more on
      // packing and blocking than on the arithmetic at these sizes.
      if (rhs.size() == 0) return;
      double* data = rhs.derived().data();
      const Eigen::Index stride = rhs.outerStride(), columns = rhs.cols();
      for (int step = 0; step < n; ++step) {
        const int t = forward ? step : n - 1 - step;
        double* rows = data + static_cast<Eigen::Index>(t) * B * stride;
        substitute_block<forward>(t, rows, stride, rows, stride, columns);
      }
    } else if constexpr (forward) {
      for (int t = 0; t < n; ++t) {
        auto block = rhs.template middleRows<B>(t * B);
        if (t > 0) block.noalias() -= couplings_[t - 1] * rhs.template middleRows<B>((t - 1) * B);
        factors_[t].template triangularView<Eigen::Lower>().solveInPlace(block);
      }
    } else {
      for (int t = n - 1; t >= 0; --t) {
        auto block = rhs.template middleRows<B>(t * B);
        if (t + 1 < n) block.noalias() -= couplings_[t].transpose() * rhs.template middleRows<B>((t + 1) * B);
        factors_[t].transpose().template triangularView<Eigen::Upper>().solveInPlace(block);
      }
    }
  }

  // Block t of the forward (L y = r) or back (L^T x = y) substitution on every column of a
  // row-major right-hand side: its block t starts at source, the solution's at rows (the same
  // place for a substitution in place), and the rows of each lie their stride apart.
  template <bool forward>
  void substitute_block(int t, const double* source, Eigen::Index source_stride, double* rows, Eigen::Index stride,
                        Eigen::Index columns) const {
    Eigen::Index c0 = 0;
    for (; c0 + 8 <= columns; c0 += 8) substitute_columns<forward, 8>(t, source + c0, source_stride, rows + c0, stride);
    for (; c0 + 4 <= columns; c0 += 4) substitute_columns<forward, 4>(t, source + c0, source_stride, rows + c0, stride);
    for (; c0 < columns; ++c0) substitute_columns<forward, 1>(t, source + c0, source_stride, rows + c0, stride);
  }

  template <bool forward, int W>
  void substitute_columns(int t, const double* source, Eigen::Index source_stride, double* rows,
                          Eigen::Index stride) const {
    constexpr int rest = B % 4;
    if constexpr (forward) {
      for (int i0 = 0; i0 + 4 <= B; i0 += 4) substitute_tile<forward, 4, W>(t, i0, source, source_stride, rows, stride);
      if constexpr (rest > 0) substitute_tile<forward, rest, W>(t, B - rest, source, source_stride, rows, stride);
    } else {
      if constexpr (rest > 0) substitute_tile<forward, rest, W>(t, B - rest, source, source_stride, rows, stride);
      for (int i0 = B - rest - 4; i0 >= 0; i0 -= 4) {
        substitute_tile<forward, 4, W>(t, i0, source, source_stride, rows, stride);
      }
    }
  }

  // Rows i0 .. i0 + G - 1 of block t, the rows solved before them (those above in L y = r,
  // those below in L^T x = y) done: the right-hand side less the coupling to the neighbouring
  // block and the solved rows, then the G x G triangle. The back substitution reads the
  // factor and the coupling transposed.
  template <bool forward, int G, int W>
  void substitute_tile(int t, int i0, const double* source, Eigen::Index source_stride, double* rows,
                       Eigen::Index stride) const {
    using Run = Eigen::Matrix<double, W, 1>;
    using ConstRow = Eigen::Map<const Run>;
    const auto entry = [](const Block& matrix, int i, int k) { return forward ? matrix(i, k) : matrix(k, i); };
    const Block& factor = factors_[t];
    Run sum[G];
    for (int i = 0; i < G; ++i) sum[i] = ConstRow(source + (i0 + i) * source_stride);
    if (forward ? t > 0 : t + 1 < blocks()) {
      const Block& coupling = couplings_[forward ? t - 1 : t];
      const double* neighbour = forward ? rows - B * stride : rows + B * stride;
      for (int k = 0; k < B; ++k) {
        for (int i = 0; i < G; ++i) sum[i].noalias() -= entry(coupling, i0 + i, k) * ConstRow(neighbour + k * stride);
      }
    }
    for (int k = forward ? 0 : i0 + G; k < (forward ? i0 : B); ++k) {
      for (int i = 0; i < G; ++i) sum[i].noalias() -= entry(factor, i0 + i, k) * ConstRow(rows + k * stride);
    }
    for (int step = 0; step < G; ++step) {
      const int i = forward ? step : G - 1 - step;
      for (int k = forward ? 0 : i + 1; k < (forward ? i : G); ++k) sum[i].noalias() -= entry(factor, i0 + i, i0 + k) * sum[k];
      sum[i] *= inverse_pivots_[t][i0 + i];
      Eigen::Map<Run>(rows + (i0 + i) * stride) = sum[i];
    }
  }
};

}  // namespace sceto::detail
