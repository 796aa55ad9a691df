#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <utility>

#include <sceto/detail/lower_cross_product.hpp>

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// c after add_lower_cross_product_tiled<Rows, Columns>(a, b, c) against Eigen's own product of
// column-major copies.
template <int Rows, int Columns>
void check_tiled_product(int rows, int size) {
  CAPTURE(Rows, Columns, rows, size);
  const RowMajor a = RowMajor::Random(rows, size);
  const RowMajor b = RowMajor::Random(rows, size);
  const Eigen::MatrixXd before = Eigen::MatrixXd::Random(size, size);
  Eigen::MatrixXd c = before;
  sceto::detail::add_lower_cross_product_tiled<Rows, Columns>(a, b, c);
  const Eigen::MatrixXd product = Eigen::MatrixXd(a).transpose() * Eigen::MatrixXd(b);
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < size; ++i) {
      if (i >= j) {
        CHECK(c(i, j) == Approx(before(i, j) + product(i, j)).epsilon(1e-13).margin(1e-12));
      } else {
        CHECK(c(i, j) == before(i, j));
      }
    }
  }
}

}  // namespace

TEST_CASE("lower cross product adds the lower triangle of a^T b and leaves the rest") {
  std::srand(11);
  // Sizes that are and are not multiples of either tile's rows and columns (4 x 8 and 8 x 16,
  // whichever the instruction set selects, both run here, and the square tiles, which have no
  // narrower tile on the diagonal), down to a single row or column.
  const std::pair<int, int> shapes[] = {{400, 64}, {37, 6}, {13, 9}, {21, 12}, {30, 17}, {8, 22}, {19, 33},
                                        {9, 40}, {11, 16}, {5, 3}, {1, 1}, {1, 8}, {0, 4}, {3, 0}};
  for (const auto& [rows, size] : shapes) {
    check_tiled_product<4, 8>(rows, size);
    check_tiled_product<8, 16>(rows, size);
    check_tiled_product<4, 4>(rows, size);
    check_tiled_product<8, 8>(rows, size);
  }
}

TEST_CASE("lower cross product with the tile the instruction set selects agrees with both tiles") {
  const RowMajor a = RowMajor::Random(23, 35), b = RowMajor::Random(23, 35);
  Eigen::MatrixXd selected = Eigen::MatrixXd::Zero(35, 35), small = selected, large = selected;
  sceto::detail::add_lower_cross_product(a, b, selected);
  sceto::detail::add_lower_cross_product_tiled<4, 8>(a, b, small);
  sceto::detail::add_lower_cross_product_tiled<8, 16>(a, b, large);
  // The tiles sum each entry over the rows in order; the entries past whole tiles are dot
  // products, so the three agree to rounding.
  CHECK((selected - small).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((selected - large).cwiseAbs().maxCoeff() < 1e-13);
}

TEST_CASE("lower cross product of a matrix with itself is the lower triangle of a Gram matrix") {
  const RowMajor a = RowMajor::Random(50, 12);
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(12, 12);
  sceto::detail::add_lower_cross_product(a, a, c);
  const Eigen::MatrixXd gram = Eigen::MatrixXd::Identity(12, 12) + Eigen::MatrixXd(a).transpose() * Eigen::MatrixXd(a);
  // A Gram matrix plus the identity is positive definite: its lower triangle factorises.
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> factor(c);
  REQUIRE(factor.info() == Eigen::Success);
  CHECK((Eigen::MatrixXd(factor.matrixL()) * Eigen::MatrixXd(factor.matrixU()) - gram).cwiseAbs().maxCoeff() < 1e-12);
}
