#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <sceto/basis.hpp>
#include <sceto/detail/quadrature.hpp>
#include <sceto/detail/symmetric_spectrum.hpp>
#include <sceto/detail/validation.hpp>
#include <sceto/workspace.hpp>

namespace sceto {

// A weighted sum of Gaussians over the workspace, in metres. Only its restriction to the
// workspace box matters: the target measure is renormalised over the box.
template <int V>
class GaussianMixture {
 public:
  using Point = Eigen::Matrix<double, V, 1>;
  using Covariance = Eigen::Matrix<double, V, V>;

  struct Component {
    double weight;
    Point mean;
    Covariance covariance;
  };

  GaussianMixture() = default;

  // Adds a component; weight > 0, finite mean, symmetric positive definite covariance.
  GaussianMixture& add(double weight, const Point& mean, const Covariance& covariance) {
    const std::string what = "GaussianMixture component " + std::to_string(components_.size());
    detail::require_positive(weight, what, "weight");
    detail::require_finite(mean, what, "mean");
    detail::require_finite(covariance, what, "covariance");
    const double scale = covariance.cwiseAbs().maxCoeff();
    if (!((covariance - covariance.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale)) {
      detail::throw_invalid(what, "covariance must be symmetric");
    }
    Eigen::LLT<Covariance> factor(covariance);
    if (factor.info() != Eigen::Success) {
      detail::throw_invalid(what, "covariance must be positive definite");
    }
    components_.push_back(Component{weight, mean, covariance});
    return *this;
  }

  // Adds a component with covariance diag(sigma^2).
  GaussianMixture& add_axis_aligned(double weight, const Point& mean, const Point& standard_deviation) {
    const std::string what = "GaussianMixture component " + std::to_string(components_.size());
    detail::require_finite(standard_deviation, what, "standard_deviation");
    for (int i = 0; i < V; ++i) {
      if (!(standard_deviation[i] > 0.0)) {
        detail::throw_invalid(what, "standard_deviation[" + std::to_string(i) +
                                        "] must be positive, got " +
                                        detail::format_number(standard_deviation[i]));
      }
    }
    return add(weight, mean, Covariance(standard_deviation.cwiseAbs2().asDiagonal()));
  }

  const std::vector<Component>& components() const { return components_; }

 private:
  std::vector<Component> components_;
};

// Non-negative density values on a regular grid of cells over the workspace box, such as the
// pixels of an image. Cell (i_0, ..., i_{V-1}) covers [i_a / n_a, (i_a + 1) / n_a] of every unit
// axis and holds values[i_0 + n_0 i_1 + n_0 n_1 i_2 + ...]; the density is constant on each cell.
// (An image with rows from the top needs its rows reversed so that axis 1 points up.)
template <int V>
struct DensityGrid {
  std::array<int, V> cells;
  std::vector<double> values;
};

// The target measure phi as its coefficients phi_k = integral over [0, 1]^V of phi(w) F_k(w) dw,
// with phi normalised to unit mass on the box (so phi_0 = 1).
template <class Basis>
class TargetMeasure {
 public:
  static constexpr int dim = Basis::dim;
  static constexpr int modes_per_axis = Basis::modes_per_axis;
  using Coefficients = typename Basis::Coefficients;

  // Accuracy the Gaussian-mixture quadrature is refined to, absolute on coefficients with
  // phi_0 = 1 (see gaussian_mixture).
  static constexpr double quadrature_tolerance = 1e-10;

  // The uniform measure, exactly: phi_0 = 1 and every other phi_k = 0, since the cosines with
  // k != 0 integrate to zero over the box.
  static TargetMeasure uniform() {
    Coefficients phi = Coefficients::Zero();
    phi[0] = 1.0;
    return TargetMeasure(phi);
  }

  // Coefficients given directly (for example saved from an earlier computation).
  // They must be those of a probability measure, as far as that shows in them: phi_0 = 1, and
  // |phi_k| <= 1 / h_k, the largest value of the basis function F_k.
  static TargetMeasure from_coefficients(const Coefficients& phi) {
    const std::string what = "TargetMeasure::from_coefficients";
    detail::require_finite(phi, what, "coefficients");
    if (!(std::abs(phi[0] - 1.0) <= 1e-9)) {
      detail::throw_invalid(what, "coefficients[0] must be 1 (the measure's total mass), got " + detail::format_number(phi[0]));
    }
    const Basis basis;
    for (int k = 1; k < Basis::num_modes; ++k) {
      const double bound = basis.inverse_normalizers()[k] * (1.0 + 1e-9);
      if (!(std::abs(phi[k]) <= bound)) {
        detail::throw_invalid(what, "coefficients[" + std::to_string(k) + "] = " + detail::format_number(phi[k]) +
                                        " exceeds 1 / h_k = " + detail::format_number(basis.inverse_normalizers()[k]) +
                                        ", which no probability measure does");
      }
    }
    return TargetMeasure(phi);
  }

  // A Gaussian mixture over the workspace, truncated to the box and renormalised. The
  // integrals use composite 16-point Gauss-Legendre rules (exponentially convergent for these
  // smooth integrands). The first grid has panels no wider than four of the narrowest standard
  // deviations (16 nodes each), so no component falls between nodes; the panel count then doubles until two
  // successive results differ by less than quadrature_tolerance (absolute; phi_0 = 1) in every
  // coefficient, and the finer result is returned, whose error is far below that difference.
  // Throws when a component is too narrow to resolve within 2^24 quadrature points, or when
  // the mixture has almost no mass inside the workspace.
  static TargetMeasure gaussian_mixture(const GaussianMixture<dim>& mixture,
                                        const Workspace<dim>& workspace) {
    const std::string what = "TargetMeasure::gaussian_mixture";
    if (mixture.components().empty()) detail::throw_invalid(what, "the mixture has no components");
    constexpr int nodes_per_panel = 16;
    const double max_points = std::ldexp(1.0, 24);
    double narrowest = std::numeric_limits<double>::infinity();
    // Only the weights' ratios matter: taken relative to the largest, their sum neither
    // overflows nor underflows, whatever their scale.
    double largest_weight = 0.0;
    for (const auto& component : mixture.components()) largest_weight = std::max(largest_weight, component.weight);
    double total_weight = 0.0;
    for (const auto& component : mixture.components()) {
      const Eigen::Matrix<double, dim, dim> scaling = workspace.inverse_extent().asDiagonal();
      const Eigen::Matrix<double, dim, dim> scaled = scaling * component.covariance * scaling;
      narrowest = std::min(narrowest, std::sqrt(std::max(detail::smallest_eigenvalue<dim>(scaled), 0.0)));
      total_weight += component.weight / largest_weight;
    }
    int panels = 2;
    while (panels < 0.25 / narrowest && panels < (1 << 24)) panels *= 2;
    Coefficients previous = Coefficients::Constant(std::numeric_limits<double>::quiet_NaN());
    for (;; panels *= 2) {
      const int n = panels * nodes_per_panel;
      if (std::pow(static_cast<double>(n), dim) > max_points) {
        detail::throw_invalid(what, "a component is too narrow for the quadrature to resolve it to " +
                                        detail::format_number(quadrature_tolerance) +
                                        " within 2^24 points; widen its covariance or use a DensityGrid");
      }
      const Eigen::VectorXd raw = integrate_mixture(mixture, largest_weight, workspace, panels, nodes_per_panel);
      // Each component integrates to its relative weight times (2 pi)^(V/2) over all of space (integrate_mixture
      // drops the Gaussian normalising constants, which the normalisation cancels).
      const double mass_inside = raw[0] / (total_weight * std::pow(2.0 * pi, 0.5 * dim));
      if (!(mass_inside > 1e-12)) {
        detail::throw_invalid(what, "the mixture has almost no mass inside the workspace (fraction " +
                                        detail::format_number(mass_inside) + ")");
      }
      const Coefficients current = normalised(raw);
      if ((current - previous).cwiseAbs().maxCoeff() < quadrature_tolerance) return TargetMeasure(current);
      previous = current;
    }
  }

  // A piecewise-constant density on a grid of cells over the box, integrated exactly.
  static TargetMeasure from_grid(const DensityGrid<dim>& grid) {
    const std::string what = "TargetMeasure::from_grid";
    long total_cells = 1;
    for (int a = 0; a < dim; ++a) {
      if (grid.cells[a] < 1) {
        detail::throw_invalid(what, "cells[" + std::to_string(a) + "] must be at least 1, got " +
                                        std::to_string(grid.cells[a]));
      }
      if (total_cells > std::numeric_limits<long>::max() / grid.cells[a]) {
        detail::throw_invalid(what, "the cell counts multiply to more than " +
                                        std::to_string(std::numeric_limits<long>::max()));
      }
      total_cells *= grid.cells[a];
    }
    if (static_cast<long>(grid.values.size()) != total_cells) {
      detail::throw_invalid(what, "the grid has " + std::to_string(grid.values.size()) +
                                      " values but its cells need " + std::to_string(total_cells));
    }
    double largest = 0.0;
    for (long i = 0; i < total_cells; ++i) {
      const double value = grid.values[static_cast<std::size_t>(i)];
      if (!std::isfinite(value) || value < 0.0) {
        detail::throw_invalid(what, "value at cell " + cell_name(grid.cells, i) +
                                        " must be finite and non-negative, got " +
                                        detail::format_number(value));
      }
      largest = std::max(largest, value);
    }
    if (!(largest > 0.0)) detail::throw_invalid(what, "the grid has zero total mass");

    // Integral of cos(k pi w) over cell j = [a, b]: (sin(k pi b) - sin(k pi a)) / (k pi), or b - a
    // for k = 0, written as 2 cos(k pi (a + b) / 2) sin(k pi (b - a) / 2) / (k pi) to avoid
    // cancellation on fine grids.
    std::array<Eigen::MatrixXd, dim> factors;
    for (int a = 0; a < dim; ++a) {
      const int n = grid.cells[a];
      factors[a].resize(modes_per_axis, n);
      for (int j = 0; j < n; ++j) {
        const double left = static_cast<double>(j) / n;
        const double right = static_cast<double>(j + 1) / n;
        factors[a](0, j) = right - left;
        for (int k = 1; k < modes_per_axis; ++k) {
          factors[a](k, j) =
              2.0 * std::cos(k * pi * 0.5 * (left + right)) * std::sin(k * pi * 0.5 * (right - left)) / (k * pi);
        }
      }
    }
    // Relative to the largest value, which the normalisation cancels: values of any scale, from
    // subnormal to near overflow, integrate alike.
    const Eigen::VectorXd values = Eigen::Map<const Eigen::VectorXd>(grid.values.data(), total_cells) / largest;
    return TargetMeasure(normalised(detail::contract_separable<dim>(values, factors)));
  }

  const Coefficients& coefficients() const { return coefficients_; }

 private:
  explicit TargetMeasure(const Coefficients& phi) : coefficients_(phi) {}

  // Raw integrals of prod_a cos(k_a pi w_a) -> phi_k: divided by the mass (the k = 0 integral)
  // and by h_k.
  static Coefficients normalised(const Eigen::VectorXd& raw) {
    const Basis basis;
    return (raw / raw[0]).cwiseProduct(basis.inverse_normalizers());
  }

  static std::string cell_name(const std::array<int, dim>& cells, long flat) {
    std::string name = "(";
    for (int a = 0; a < dim; ++a) {
      name += std::to_string(flat % cells[a]) + (a + 1 < dim ? ", " : ")");
      flat /= cells[a];
    }
    return name;
  }

  // Raw integrals of the mixture density, with weights relative to weight_unit, times
  // prod_a cos(k_a pi w_a), unnormalised.
  static Eigen::VectorXd integrate_mixture(const GaussianMixture<dim>& mixture, double weight_unit,
                                           const Workspace<dim>& workspace, int panels, int nodes_per_panel) {
    std::vector<double> rule_nodes, rule_weights;
    detail::gauss_legendre(nodes_per_panel, rule_nodes, rule_weights);
    const int n = panels * nodes_per_panel;
    Eigen::VectorXd nodes(n), weights(n);
    for (int p = 0; p < panels; ++p) {
      for (int j = 0; j < nodes_per_panel; ++j) {
        nodes[p * nodes_per_panel + j] = (p + 0.5 * (rule_nodes[j] + 1.0)) / panels;
        weights[p * nodes_per_panel + j] = 0.5 * rule_weights[j] / panels;
      }
    }

    // Each component in unit-box coordinates: mean (mu - lo) / L, precision from the
    // Cholesky factor of diag(1/L) Sigma diag(1/L). Constant factors cancel in the normalisation
    // except each component's weight / sqrt(det Sigma_unit).
    using Point = Eigen::Matrix<double, dim, 1>;
    using Matrix = Eigen::Matrix<double, dim, dim>;
    struct UnitComponent {
      Point mean;
      Matrix inverse_factor;
      double scale;
    };
    std::vector<UnitComponent> unit_components;
    for (const auto& component : mixture.components()) {
      const Matrix scaling = workspace.inverse_extent().asDiagonal();
      const Matrix covariance = scaling * component.covariance * scaling;
      const Eigen::LLT<Matrix> factor(covariance);
      const Matrix lower = factor.matrixL();
      unit_components.push_back(UnitComponent{
          workspace.to_unit(component.mean),
          lower.template triangularView<Eigen::Lower>().solve(Matrix::Identity()),
          component.weight / weight_unit / lower.diagonal().prod()});
    }

    long total = 1;
    for (int a = 0; a < dim; ++a) total *= n;
    Eigen::VectorXd tensor(total);
    for (long flat = 0; flat < total; ++flat) {
      Point w;
      double weight = 1.0;
      long rest = flat;
      for (int a = 0; a < dim; ++a) {
        const long j = rest % n;
        rest /= n;
        w[a] = nodes[j];
        weight *= weights[j];
      }
      double density = 0.0;
      for (const auto& component : unit_components) {
        density += component.scale *
                   std::exp(-0.5 * (component.inverse_factor * (w - component.mean)).squaredNorm());
      }
      tensor[flat] = weight * density;
    }

    std::array<Eigen::MatrixXd, dim> factors;
    for (int a = 0; a < dim; ++a) {
      factors[a].resize(modes_per_axis, n);
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < modes_per_axis; ++k) factors[a](k, j) = std::cos(k * pi * nodes[j]);
      }
    }
    return detail::contract_separable<dim>(tensor, factors);
  }

  static constexpr double pi = 3.141592653589793238462643383279502884;

  Coefficients coefficients_;
};

}  // namespace sceto
