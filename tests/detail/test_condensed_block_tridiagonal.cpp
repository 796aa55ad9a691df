#include <catch2/catch.hpp>

#include <stdexcept>

#include <Eigen/Cholesky>

#include <sceto/detail/condensed_block_tridiagonal.hpp>

// Stages of N states and M controls, coupled to the next stage's states only; the condensed
// solves must agree with a dense factorisation of the whole matrix. Every other stage has a
// diagonal control block (as a single integrator's), which takes its own path.
TEMPLATE_TEST_CASE_SIG("condensed block-tridiagonal solves like a dense factorisation", "", ((int N, int M), N, M),
                       (2, 2), (4, 2), (3, 5), (8, 8)) {
  constexpr int B = N + M;
  using Block = Eigen::Matrix<double, B, B>;
  const int blocks = 7;
  sceto::detail::CondensedBlockTridiagonal<N, M> banded;
  banded.resize(blocks);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(B * blocks, B * blocks);
  std::srand(11);
  for (int t = 0; t < blocks; ++t) {
    const Block r = Block::Random();
    banded.diagonal[t] = r * r.transpose() + 4.0 * B * Block::Identity();
    if (t % 2 == 1) {
      auto controls = banded.diagonal[t].template bottomRightCorner<M, M>();
      const Eigen::Matrix<double, M, 1> pivots = controls.diagonal().array() + B * B;
      controls = pivots.asDiagonal();
    }
    dense.block<B, B>(B * t, B * t) = banded.diagonal[t];
    if (t + 1 < blocks) {
      banded.sub_diagonal[t].setZero();
      banded.sub_diagonal[t].template topRows<N>().setRandom();
      dense.block<B, B>(B * (t + 1), B * t) = banded.sub_diagonal[t];
      dense.block<B, B>(B * t, B * (t + 1)) = banded.sub_diagonal[t].transpose();
    }
  }
  REQUIRE(banded.factorize());
  const Eigen::LLT<Eigen::MatrixXd> reference(dense);

  Eigen::VectorXd vector = Eigen::VectorXd::Random(B * blocks);
  const Eigen::VectorXd expected_vector = reference.solve(vector);
  banded.solve_in_place(vector);
  CHECK((vector - expected_vector).cwiseAbs().maxCoeff() < 1e-12);

  // Right-hand sides zero on the controls: the states' rows by K alone (row-major, as the
  // solver's low-rank factor is stored), the controls recovered from them.
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(B * blocks, 13);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> states(N * blocks, 13);
  states.setRandom();
  for (int t = 0; t < blocks; ++t) full.middleRows<N>(B * t) = states.middleRows<N>(N * t);
  const Eigen::MatrixXd expected = reference.solve(full);
  banded.solve_states_in_place(states);
  for (int t = 0; t < blocks; ++t) {
    CHECK((states.middleRows<N>(N * t) - expected.middleRows<N>(B * t)).cwiseAbs().maxCoeff() < 1e-12);
  }
  Eigen::VectorXd column = Eigen::VectorXd::Constant(B * blocks, 99.0);  // controls overwritten
  for (int t = 0; t < blocks; ++t) column.segment<N>(B * t) = states.col(4).segment<N>(N * t);
  banded.controls_from_states(column);
  CHECK((column - expected.col(4)).cwiseAbs().maxCoeff() < 1e-12);

  // A + U U^T for U zero on the controls: the correction (I + V V^T)^-1 between the halves of
  // the states' solve, V = L^-1 U from their forward substitution.
  const int rank = 5;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> low_rank(N * blocks, rank);
  low_rank.setRandom();
  Eigen::MatrixXd updated = dense;
  {
    Eigen::MatrixXd embedded = Eigen::MatrixXd::Zero(B * blocks, rank);
    for (int t = 0; t < blocks; ++t) embedded.middleRows<N>(B * t) = low_rank.middleRows<N>(N * t);
    updated += embedded * embedded.transpose();
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> solved(N * blocks, rank);
  banded.forward_substitute_states(low_rank, solved);
  const Eigen::MatrixXd capacitance = Eigen::MatrixXd::Identity(rank, rank) + solved.transpose() * solved;
  const Eigen::LLT<Eigen::MatrixXd> capacitance_factor(capacitance);
  Eigen::VectorXd corrected = Eigen::VectorXd::Random(B * blocks);
  const Eigen::VectorXd expected_corrected = updated.llt().solve(corrected);
  banded.solve_in_place(corrected, [&](Eigen::VectorXd& w) {
    const Eigen::VectorXd projected = capacitance_factor.solve(solved.transpose() * w);
    w -= solved * projected;
  });
  CHECK((corrected - expected_corrected).cwiseAbs().maxCoeff() < 1e-12);

  // The product uses the stored blocks, which factorising keeps.
  const Eigen::VectorXd x = Eigen::VectorXd::Random(B * blocks);
  Eigen::VectorXd product(B * blocks);
  banded.multiply(x, product);
  CHECK((product - dense * x).cwiseAbs().maxCoeff() < 1e-12);

  // Not positive definite: through a diagonal control block, through a full one, and through
  // the condensed states alone (a positive definite D_uu whose Schur complement is not).
  banded.diagonal[3].template bottomRightCorner<M, M>() = -Eigen::Matrix<double, M, M>::Identity();
  CHECK_FALSE(banded.factorize());
  const Block kept = banded.diagonal[2];
  banded.diagonal[2].template bottomRightCorner<M, M>().setIdentity();
  banded.diagonal[2](B - 1, B - 2) = banded.diagonal[2](B - 2, B - 1) = 2.0;
  CHECK_FALSE(banded.factorize());
  banded.diagonal[2] = kept;
  banded.diagonal[3] = Block::Identity();
  banded.diagonal[3].template bottomLeftCorner<M, N>().setConstant(2.0);
  banded.diagonal[3].template topRightCorner<N, M>().setConstant(2.0);
  CHECK_FALSE(banded.factorize());

  // A coupling to the next stage's controls breaks the structure the condensing relies on.
  banded.sub_diagonal[2](B - 1, 0) = 1.0;
  CHECK_THROWS_AS(banded.factorize(), std::logic_error);
}
