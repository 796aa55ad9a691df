#pragma once

#include <Eigen/Core>

namespace sceto::detail {

// c += a^T b on the lower triangle of c (entries (i, j) with i >= j; the rest of c is left
// alone), for row-major a and b of equal size. This is the capacitance of the solver's
// Woodbury step, a K x K product over thousands of rows: tiles of four rows by eight columns
// of c accumulate in registers (eight independent vector sums, enough to keep both FMA units
// busy), each reading a run of four from a row of a and of eight from the same row of b.
// Eigen's blocked product would allocate its packing buffers at these sizes, and its
// coefficient-wise lazy product reads each row once per coefficient.
template <class Left, class Right, class Result>
void add_lower_cross_product(const Eigen::MatrixBase<Left>& a, const Eigen::MatrixBase<Right>& b,
                             Eigen::MatrixBase<Result>& c) {
  static_assert(Left::IsRowMajor && Right::IsRowMajor, "the factors are read row by row");
  using Run = Eigen::Matrix<double, 8, 1>;
  const Eigen::Index rows = a.rows();
  const Eigen::Index size = a.cols();
  const Eigen::Index stride_a = a.derived().outerStride(), stride_b = b.derived().outerStride();
  Eigen::Index j0 = 0;
  for (; j0 + 8 <= size; j0 += 8) {
    Eigen::Index i0 = j0;
    for (; i0 + 4 <= size; i0 += 4) {
      Run sum[4] = {Run::Zero(), Run::Zero(), Run::Zero(), Run::Zero()};
      const double* left = a.derived().data() + i0;
      const double* right = b.derived().data() + j0;
      for (Eigen::Index r = 0; r < rows; ++r, left += stride_a, right += stride_b) {
        const Eigen::Map<const Run> run(right);
        for (int i = 0; i < 4; ++i) sum[i].noalias() += left[i] * run;
      }
      // The tiles that meet the diagonal also hold entries above it, which are dropped.
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 8 && j0 + j <= i0 + i; ++j) c(i0 + i, j0 + j) += sum[i][j];
      }
    }
    // Rows of c past the last whole tile.
    for (Eigen::Index i = i0; i < size; ++i) {
      for (Eigen::Index j = j0; j < j0 + 8; ++j) c(i, j) += a.col(i).dot(b.col(j));
    }
  }
  // Columns of c past the last whole tile, when the size is not a multiple of eight.
  for (Eigen::Index j = j0; j < size; ++j) {
    for (Eigen::Index i = j; i < size; ++i) c(i, j) += a.col(i).dot(b.col(j));
  }
}

}  // namespace sceto::detail
