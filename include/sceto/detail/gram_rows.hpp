#pragma once

#include <Eigen/Core>

namespace sceto::detail {

// Rows of one kind of one obstacle or pair over a plan's steps: the row of step t has the
// weight weight[t] and the terms a_t = now_scale now_t at p_t and b_t = next_t at p_{t+1}, with
// now_t and next_t P-vectors stored one after another.
struct GramRows {
  const double* weight;
  const double* now;
  const double* next;
  double now_scale;
};

// Whether add_gram_rows() vectorises across steps, entry by entry of the P x P products, or
// within each step's products. Across steps needs stride-P loads, which AVX and AVX-512 take in
// a few shuffles (the lab's Gram 3.1 -> 1.3 ms per plan with AVX2, 3.0 -> 0.7 ms with
// AVX-512); with SSE2's two doubles, a step's 2 x 2 products fill the vectors as they are
// (1.2 against 1.9 ms).
#if defined(EIGEN_VECTORIZE_AVX)
constexpr bool gram_rows_across_steps = true;
#else
constexpr bool gram_rows_across_steps = false;
#endif

// The rows of every kind into step t's column-major P x P sums: w a_t a_t^T into
// now_sum[t P^2 ...], w b_t b_t^T into next_sum and w b_t a_t^T into across_sum, the Gauss-Newton
// terms of blocks (t, t), (t + 1, t + 1) and (t + 1, t). The kinds are summed per step, so each
// sum is read and written once. The outputs must not overlap the inputs or each other
// (__restrict, which GCC, Clang and MSVC take, tells the compiler so, without which it does not
// vectorise across steps).
template <int P, int Kinds, bool AcrossSteps = gram_rows_across_steps>
void add_gram_rows(Eigen::Index steps, const GramRows (&rows)[Kinds], double* __restrict now_sum,
                   double* __restrict next_sum, double* __restrict across_sum) {
  if constexpr (AcrossSteps) {
    const double* __restrict weight[Kinds];
    const double* __restrict now[Kinds];
    const double* __restrict next[Kinds];
    for (int k = 0; k < Kinds; ++k) {
      weight[k] = rows[k].weight;
      now[k] = rows[k].now;
      next[k] = rows[k].next;
    }
    for (Eigen::Index t = 0; t < steps; ++t) {
      for (int j = 0; j < P; ++j) {
        for (int i = 0; i < P; ++i) {
          double now_entry = 0.0, next_entry = 0.0, across_entry = 0.0;
          for (int k = 0; k < Kinds; ++k) {
            const double w = weight[k][t], scale = rows[k].now_scale;
            now_entry += scale * scale * w * now[k][t * P + i] * now[k][t * P + j];
            next_entry += w * next[k][t * P + i] * next[k][t * P + j];
            across_entry += scale * w * next[k][t * P + i] * now[k][t * P + j];
          }
          now_sum[t * P * P + j * P + i] += now_entry;
          next_sum[t * P * P + j * P + i] += next_entry;
          across_sum[t * P * P + j * P + i] += across_entry;
        }
      }
    }
  } else {
    using Position = Eigen::Matrix<double, P, 1>;
    using Outer = Eigen::Matrix<double, P, P>;
    for (Eigen::Index t = 0; t < steps; ++t) {
      Outer now_entry = Outer::Zero(), next_entry = Outer::Zero(), across_entry = Outer::Zero();
      for (int k = 0; k < Kinds; ++k) {
        const double w = rows[k].weight[t];
        const Position a = rows[k].now_scale * Eigen::Map<const Position>(rows[k].now + t * P);
        const Eigen::Map<const Position> b(rows[k].next + t * P);
        const Position weighted_b = w * b;
        now_entry.noalias() += (w * a) * a.transpose();
        next_entry.noalias() += weighted_b * b.transpose();
        across_entry.noalias() += weighted_b * a.transpose();
      }
      Eigen::Map<Outer>(now_sum + t * P * P) += now_entry;
      Eigen::Map<Outer>(next_sum + t * P * P) += next_entry;
      Eigen::Map<Outer>(across_sum + t * P * P) += across_entry;
    }
  }
}

}  // namespace sceto::detail
