#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace sceto::detail {

// Spectra of small symmetric matrices. Positions and controls are two-dimensional in every
// planner we ship, and a symmetric 2 x 2 matrix has its eigenvalues in closed form, which also
// spares each solver instantiation Eigen's iterative eigensolver (a large share of its compile
// time). Other sizes use that eigensolver.

// The eigenvalues of a symmetric 2 x 2 matrix are mean +- radius. The radius is a plain square
// root of squares where those cannot overflow or underflow; std::hypot, which guards against
// both, costs several times as much (a solver takes two spectra per sample and step).
inline void symmetric_2x2_spectrum(const Eigen::Matrix2d& symmetric, double& mean, double& radius) {
  mean = 0.5 * (symmetric(0, 0) + symmetric(1, 1));
  const double half_difference = 0.5 * (symmetric(0, 0) - symmetric(1, 1)), coupling = symmetric(0, 1);
  const double largest = std::max(std::abs(half_difference), std::abs(coupling));
  radius = largest > 1e-150 && largest < 1e150 ? std::sqrt(half_difference * half_difference + coupling * coupling)
                                               : std::hypot(half_difference, coupling);
}

template <int P>
double smallest_eigenvalue(const Eigen::Matrix<double, P, P>& symmetric) {
  if constexpr (P == 2) {
    double mean, radius;
    symmetric_2x2_spectrum(symmetric, mean, radius);
    return mean - radius;
  } else {
    // Dynamic size, so that the checks of every model share one eigensolver; they run once
    // per problem, not per iteration.
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(symmetric), Eigen::EigenvaluesOnly)
        .eigenvalues()
        .minCoeff();
  }
}

// The nearest positive semidefinite matrix to a symmetric one (in the Frobenius norm): its
// eigen-decomposition with the negative eigenvalues set to zero. The Newton matrix keeps only
// this part of the ergodic metric's curvature at each sample, and of each sample's whole block
// where it is not positive definite with the barrier Hessians as they are.
template <int P>
Eigen::Matrix<double, P, P> psd_projection(const Eigen::Matrix<double, P, P>& symmetric) {
  if constexpr (P == 2) {
    // With both eigenvalues of one sign the answer is the matrix or zero; otherwise it is the
    // larger eigenvalue times the projector onto its eigenvector,
    // (A - lambda_min I) / (lambda_max - lambda_min), which needs no eigenvector.
    double mean, radius;
    symmetric_2x2_spectrum(symmetric, mean, radius);
    const double lambda_max = mean + radius, lambda_min = mean - radius;
    if (lambda_min >= 0.0) return symmetric;
    if (lambda_max <= 0.0) return Eigen::Matrix<double, P, P>::Zero();
    return (lambda_max / (2.0 * radius)) * (symmetric - lambda_min * Eigen::Matrix<double, P, P>::Identity());
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, P, P>> spectrum(symmetric);
    const Eigen::Matrix<double, P, 1> clipped = spectrum.eigenvalues().cwiseMax(0.0);
    return spectrum.eigenvectors() * clipped.asDiagonal() * spectrum.eigenvectors().transpose();
  }
}

}  // namespace sceto::detail
