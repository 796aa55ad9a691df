#pragma once

#include <Eigen/Core>

namespace sceto::detail {

// c(i0 + i, j0 + j) += (a^T b)(i0 + i, j0 + j) for i < Rows, j < Width and j0 + j <= i0 + i: a
// tile of Rows x Width sums in registers, each row of a and b read once as a run of Rows from
// a's row and of Width from b's. Entries of the tile above the diagonal are dropped.
template <int Rows, int Width, class Left, class Right, class Result>
void add_lower_tile(const Eigen::MatrixBase<Left>& a, const Eigen::MatrixBase<Right>& b, Eigen::MatrixBase<Result>& c,
                    Eigen::Index i0, Eigen::Index j0) {
  using Run = Eigen::Matrix<double, Width, 1>;
  const Eigen::Index stride_a = a.derived().outerStride(), stride_b = b.derived().outerStride();
  Run sum[Rows];
  for (int i = 0; i < Rows; ++i) sum[i].setZero();
  const double* left = a.derived().data() + i0;
  const double* right = b.derived().data() + j0;
  for (Eigen::Index r = 0; r < a.rows(); ++r, left += stride_a, right += stride_b) {
    const Eigen::Map<const Run> run(right);
    for (int i = 0; i < Rows; ++i) sum[i].noalias() += left[i] * run;
  }
  for (int i = 0; i < Rows; ++i) {
    for (int j = 0; j < Width && j0 + j <= i0 + i; ++j) c(i0 + i, j0 + j) += sum[i][j];
  }
}

// c += a^T b on the lower triangle of c (entries (i, j) with i >= j; the rest of c is left
// alone), for row-major a and b of equal size. This is the capacitance of the solver's
// Woodbury step, a K x K product over thousands of rows, taken in register tiles (see
// add_lower_tile) down each block of Columns columns of c. Eigen's blocked product would
// allocate its packing buffers at these sizes, and its coefficient-wise lazy product reads each
// row once per coefficient. The Rows rows where a block meets the diagonal have no entries
// right of their own Rows columns, so their tile is Rows wide: a full-width one would spend
// half its products above the diagonal.
template <int Rows, int Columns, class Left, class Right, class Result>
void add_lower_cross_product_tiled(const Eigen::MatrixBase<Left>& a, const Eigen::MatrixBase<Right>& b,
                                   Eigen::MatrixBase<Result>& c) {
  static_assert(Left::IsRowMajor && Right::IsRowMajor, "the factors are read row by row");
  // Rows past the last whole tile of a column block then lie below its columns, and a block
  // past its diagonal tile has whole tiles left only when they span the block.
  static_assert(Columns == Rows || Columns == 2 * Rows, "a tile's columns are its rows or twice as many");
  const Eigen::Index size = a.cols();
  Eigen::Index j0 = 0;
  for (; j0 + Columns <= size; j0 += Columns) {
    Eigen::Index i0 = j0;
    if constexpr (Columns > Rows) {
      add_lower_tile<Rows, Rows>(a, b, c, i0, j0);
      i0 += Rows;
    }
    for (; i0 + Rows <= size; i0 += Rows) add_lower_tile<Rows, Columns>(a, b, c, i0, j0);
    // Rows of c past the last whole tile.
    for (Eigen::Index i = i0; i < size; ++i) {
      for (Eigen::Index j = j0; j < j0 + Columns; ++j) c(i, j) += a.col(i).dot(b.col(j));
    }
  }
  // Columns of c past the last whole tile, when the size is not a multiple of the tile's.
  for (Eigen::Index j = j0; j < size; ++j) {
    for (Eigen::Index i = j; i < size; ++i) c(i, j) += a.col(i).dot(b.col(j));
  }
}

// The tile fills about half of the vector registers with independent sums: eight or more keep
// both FMA units busy, fewer leave them waiting on the FMA's latency. AVX-512 has 32 registers
// of eight doubles, so a tile of 8 x 16 holds sixteen; otherwise 4 x 8 holds eight AVX2 sums of
// four doubles (sixteen SSE2 sums of two).
template <class Left, class Right, class Result>
void add_lower_cross_product(const Eigen::MatrixBase<Left>& a, const Eigen::MatrixBase<Right>& b,
                             Eigen::MatrixBase<Result>& c) {
#if defined(EIGEN_VECTORIZE_AVX512)
  add_lower_cross_product_tiled<8, 16>(a, b, c);
#else
  add_lower_cross_product_tiled<4, 8>(a, b, c);
#endif
}

}  // namespace sceto::detail
