#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <utility>

#include <sceto/detail/lower_cross_product.hpp>

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

TEST_CASE("lower cross product adds the lower triangle of a^T b and leaves the rest") {
  std::srand(11);
  // Sizes that are and are not multiples of the tile's four rows and eight columns, down to a
  // single row or column.
  const std::pair<int, int> shapes[] = {{400, 64}, {37, 6}, {13, 9}, {21, 12}, {30, 17}, {8, 22},
                                        {5, 3}, {1, 1}, {1, 8}, {0, 4}, {3, 0}};
  for (const auto& [rows, size] : shapes) {
    CAPTURE(rows, size);
    const RowMajor a = RowMajor::Random(rows, size);
    const RowMajor b = RowMajor::Random(rows, size);
    const Eigen::MatrixXd before = Eigen::MatrixXd::Random(size, size);
    Eigen::MatrixXd c = before;
    sceto::detail::add_lower_cross_product(a, b, c);

    // The reference: Eigen's own product of column-major copies.
    const Eigen::MatrixXd product = Eigen::MatrixXd(a).transpose() * Eigen::MatrixXd(b);
    for (int j = 0; j < size; ++j) {
      for (int i = 0; i < size; ++i) {
        if (i >= j) {
          CHECK(c(i, j) == Approx(before(i, j) + product(i, j)).margin(1e-12));
        } else {
          CHECK(c(i, j) == before(i, j));
        }
      }
    }
  }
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
