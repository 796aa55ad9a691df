#include <catch2/catch.hpp>

#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>

#include <sceto/detail/block_tridiagonal.hpp>

// Row-major right-hand sides are solved in register tiles of four rows (a block size that is
// not a multiple of four leaves a smaller last tile) by eight, four or single columns (13 columns
// take one of each); column-major ones by Eigen's products.
TEMPLATE_TEST_CASE_SIG("block-tridiagonal Cholesky solves like a dense factorisation", "", ((int B), B), 3, 4, 8, 9, 12) {
  using Block = Eigen::Matrix<double, B, B>;
  const int blocks = 6;
  sceto::detail::BlockTridiagonal<B> banded;
  banded.resize(blocks);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(B * blocks, B * blocks);
  std::srand(7);
  for (int t = 0; t < blocks; ++t) {
    const Block r = Block::Random();
    banded.diagonal[t] = r * r.transpose() + 4.0 * B * Block::Identity();
    dense.block<B, B>(B * t, B * t) = banded.diagonal[t];
    if (t + 1 < blocks) {
      banded.sub_diagonal[t] = Block::Random();
      dense.block<B, B>(B * (t + 1), B * t) = banded.sub_diagonal[t];
      dense.block<B, B>(B * t, B * (t + 1)) = banded.sub_diagonal[t].transpose();
    }
  }
  REQUIRE(banded.factorize());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(B * blocks, 13);
  const Eigen::MatrixXd expected = dense.llt().solve(rhs);
  // A row-major right-hand side, as the solver's low-rank factor is stored.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = rhs;
  banded.solve_in_place(rhs);
  CHECK((rhs - expected).cwiseAbs().maxCoeff() < 1e-12);
  banded.solve_in_place(rows);
  CHECK((rows - expected).cwiseAbs().maxCoeff() < 1e-12);
  Eigen::VectorXd vector = Eigen::VectorXd::Random(B * blocks);
  const Eigen::VectorXd expected_vector = dense.llt().solve(vector);
  banded.solve_in_place(vector);
  CHECK((vector - expected_vector).cwiseAbs().maxCoeff() < 1e-12);

  // The halves of a solve, A = L L^T: the forward substitution gives L^-1 R with L the dense
  // Cholesky factor (unique for a positive definite A, and block bidiagonal here), the back
  // substitution of that gives A^-1 R; by vectors, row-major and column-major columns.
  const Eigen::LLT<Eigen::MatrixXd> dense_factor(dense);
  Eigen::MatrixXd halves = Eigen::MatrixXd::Random(B * blocks, 13);
  const Eigen::MatrixXd expected_forward = dense_factor.matrixL().solve(halves);
  const Eigen::MatrixXd expected_solution = dense_factor.solve(halves);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> halves_rows = halves;
  Eigen::VectorXd halves_vector = halves.col(5);
  // Out of place, from a source left as it was, into a matrix that held other values.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> source = halves_rows;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> forward =
      Eigen::MatrixXd::Constant(B * blocks, 13, 99.0);
  banded.forward_substitute(source, forward);
  CHECK((forward - expected_forward).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(source == halves_rows);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> narrow(B * blocks, 12);
  CHECK_THROWS_AS(banded.forward_substitute(source, narrow), std::invalid_argument);
  banded.forward_substitute_in_place(halves);
  banded.forward_substitute_in_place(halves_rows);
  banded.forward_substitute_in_place(halves_vector);
  CHECK((halves - expected_forward).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((halves_rows - expected_forward).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((halves_vector - expected_forward.col(5)).cwiseAbs().maxCoeff() < 1e-12);
  banded.back_substitute_in_place(halves);
  banded.back_substitute_in_place(halves_rows);
  banded.back_substitute_in_place(halves_vector);
  CHECK((halves - expected_solution).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((halves_rows - expected_solution).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((halves_vector - expected_solution.col(5)).cwiseAbs().maxCoeff() < 1e-12);

  // The product uses the stored blocks, which factorising keeps.
  const Eigen::VectorXd x = Eigen::VectorXd::Random(B * blocks);
  Eigen::VectorXd product(B * blocks);
  banded.multiply(x, product);
  CHECK((product - dense * x).cwiseAbs().maxCoeff() < 1e-12);

  // An indefinite matrix is reported, not factorised, and so is one with a NaN.
  const Block kept = banded.diagonal[3];
  banded.diagonal[3] = -Block::Identity();
  CHECK_FALSE(banded.factorize());
  banded.diagonal[3] = kept;
  REQUIRE(banded.factorize());
  banded.diagonal[4](B - 1, B - 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(banded.factorize());
}

// The fixed-size factorisation of one block and its substitutions on several columns (and on
// rows, as the condensed matrix applies them to its control blocks' couplings), against
// Eigen's LLT.
TEMPLATE_TEST_CASE_SIG("fixed-size Cholesky and substitutions match Eigen's LLT", "", ((int B), B), 1, 2, 3, 5) {
  using Block = Eigen::Matrix<double, B, B>;
  std::srand(11);
  const Block r = Block::Random();
  Block a = r * r.transpose() + B * Block::Identity();
  const Block dense = a;
  a.template triangularView<Eigen::StrictlyUpper>().setConstant(std::numeric_limits<double>::quiet_NaN());
  Block factor = Block::Zero();
  Eigen::Matrix<double, B, 1> inverse_diagonal = Eigen::Matrix<double, B, 1>::Zero();
  REQUIRE(sceto::detail::fixed_size_cholesky(a, factor, inverse_diagonal));
  const Eigen::LLT<Block> reference(dense);
  const Block expected_factor = reference.matrixL();
  CHECK((factor - expected_factor).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((inverse_diagonal.cwiseProduct(factor.diagonal()).array() - 1.0).abs().maxCoeff() < 1e-14);

  const Eigen::Matrix<double, B, 3> columns = Eigen::Matrix<double, B, 3>::Random();
  Eigen::Matrix<double, B, 3> x = columns;
  sceto::detail::fixed_size_forward_substitute(factor, inverse_diagonal, x);
  const Eigen::Matrix<double, B, 3> forward = reference.matrixL().solve(columns);
  CHECK((x - forward).cwiseAbs().maxCoeff() < 1e-12);
  Eigen::Matrix<double, 3, B> rows = columns.transpose();
  sceto::detail::fixed_size_right_substitute_transposed(factor, inverse_diagonal, rows);
  CHECK((rows - forward.transpose()).cwiseAbs().maxCoeff() < 1e-12);
  sceto::detail::fixed_size_back_substitute(factor, inverse_diagonal, x);
  const Eigen::Matrix<double, B, 3> solved = reference.solve(columns);
  CHECK((x - solved).cwiseAbs().maxCoeff() < 1e-12);

  a(B - 1, B - 1) = -1.0;
  CHECK_FALSE(sceto::detail::fixed_size_cholesky(a, factor, inverse_diagonal));
}
