#pragma once

#include <Eigen/Core>

namespace sceto::detail {

// c += a^T b on the lower triangle of c (entries (i, j) with i >= j; the rest of c is left
// alone), for row-major a and b of equal size. This is the capacitance of the solver's
// Woodbury step, a K x K product over thousands of rows: 4 x 4 tiles accumulate in
// registers, each reading contiguous runs of four from a row of a and of b. Eigen's blocked
// product would allocate its packing buffers at these sizes, and its coefficient-wise lazy
// product reads each row once per coefficient.
template <class Left, class Right, class Result>
void add_lower_cross_product(const Eigen::MatrixBase<Left>& a, const Eigen::MatrixBase<Right>& b,
                             Eigen::MatrixBase<Result>& c) {
  static_assert(Left::IsRowMajor && Right::IsRowMajor, "the factors are read row by row");
  constexpr int tile = 4;
  const Eigen::Index rows = a.rows();
  const Eigen::Index size = a.cols();
  const Eigen::Index tiled = size - size % tile;
  for (Eigen::Index j0 = 0; j0 < tiled; j0 += tile) {
    for (Eigen::Index i0 = j0; i0 < tiled; i0 += tile) {
      Eigen::Matrix<double, tile, tile> sum = Eigen::Matrix<double, tile, tile>::Zero();
      for (Eigen::Index r = 0; r < rows; ++r) {
        sum.noalias() += a.row(r).template segment<tile>(i0).transpose() * b.row(r).template segment<tile>(j0);
      }
      if (i0 == j0) {
        c.template block<tile, tile>(i0, j0).template triangularView<Eigen::Lower>() += sum;
      } else {
        c.template block<tile, tile>(i0, j0) += sum;
      }
    }
  }
  // Rows of c past the last whole tile, when the size is not a multiple of it.
  for (Eigen::Index i = tiled; i < size; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) c(i, j) += a.col(i).dot(b.col(j));
  }
}

}  // namespace sceto::detail
