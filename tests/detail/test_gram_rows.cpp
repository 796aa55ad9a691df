#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <vector>

#include <sceto/detail/gram_rows.hpp>

namespace {

// add_gram_rows<P, Kinds, AcrossSteps> on random rows against the sums of outer products
// written out step by step, added to sums that start non-zero.
template <int P, int Kinds, bool AcrossSteps>
void check_gram_rows(Eigen::Index steps) {
  CAPTURE(P, Kinds, AcrossSteps, steps);
  using Position = Eigen::Matrix<double, P, 1>;
  using Outer = Eigen::Matrix<double, P, P>;
  std::vector<Eigen::VectorXd> weights, nows, nexts;
  sceto::detail::GramRows rows[Kinds];
  for (int k = 0; k < Kinds; ++k) {
    weights.push_back(Eigen::VectorXd::Random(steps).cwiseAbs());
    nows.push_back(Eigen::VectorXd::Random(steps * P));
    nexts.push_back(Eigen::VectorXd::Random(steps * P));
  }
  const double scales[] = {-0.8, 1.0};
  for (int k = 0; k < Kinds; ++k) rows[k] = {weights[k].data(), nows[k].data(), nexts[k].data(), scales[k % 2]};
  const Eigen::MatrixXd start_now = Eigen::MatrixXd::Random(P * P, steps);
  const Eigen::MatrixXd start_next = Eigen::MatrixXd::Random(P * P, steps);
  const Eigen::MatrixXd start_across = Eigen::MatrixXd::Random(P * P, steps);
  Eigen::MatrixXd now = start_now, next = start_next, across = start_across;
  sceto::detail::add_gram_rows<P, Kinds, AcrossSteps>(steps, rows, now.data(), next.data(), across.data());
  for (Eigen::Index t = 0; t < steps; ++t) {
    Outer expected_now = Eigen::Map<const Outer>(start_now.col(t).data());
    Outer expected_next = Eigen::Map<const Outer>(start_next.col(t).data());
    Outer expected_across = Eigen::Map<const Outer>(start_across.col(t).data());
    for (int k = 0; k < Kinds; ++k) {
      const double w = weights[k][t];
      const Position a = rows[k].now_scale * nows[k].template segment<P>(t * P);
      const Position b = nexts[k].template segment<P>(t * P);
      expected_now += w * a * a.transpose();
      expected_next += w * b * b.transpose();
      expected_across += w * b * a.transpose();
    }
    CHECK((Eigen::Map<const Outer>(now.col(t).data()) - expected_now).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((Eigen::Map<const Outer>(next.col(t).data()) - expected_next).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((Eigen::Map<const Outer>(across.col(t).data()) - expected_across).cwiseAbs().maxCoeff() < 1e-14);
  }
}

}  // namespace

TEST_CASE("Gram rows add each step's outer products of one or two kinds of rows, either way of vectorising") {
  std::srand(5);
  for (const Eigen::Index steps : {Eigen::Index(1), Eigen::Index(7), Eigen::Index(199)}) {
    check_gram_rows<2, 1, true>(steps);
    check_gram_rows<2, 1, false>(steps);
    check_gram_rows<2, 2, true>(steps);
    check_gram_rows<2, 2, false>(steps);
    check_gram_rows<3, 2, true>(steps);
    check_gram_rows<3, 2, false>(steps);
  }
}

TEST_CASE("Gram rows with no steps leave the sums alone") {
  const double weight = 1.0, now[2] = {1.0, 2.0}, next[2] = {3.0, 4.0};
  const sceto::detail::GramRows rows[] = {{&weight, now, next, 1.0}};
  double now_sum[4] = {1, 2, 3, 4}, next_sum[4] = {5, 6, 7, 8}, across_sum[4] = {9, 10, 11, 12};
  sceto::detail::add_gram_rows<2, 1>(0, rows, now_sum, next_sum, across_sum);
  CHECK(now_sum[3] == 4.0);
  CHECK(next_sum[0] == 5.0);
  CHECK(across_sum[2] == 11.0);
}
