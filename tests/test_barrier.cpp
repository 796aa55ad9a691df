#include <cmath>
#include <limits>
#include <random>
#include <variant>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/barrier.hpp>
#include <sceto/detail/segment_minimum.hpp>
#include <sceto/dynamics.hpp>

#include <Eigen/Geometry>

#include "finite_difference.hpp"

using Catch::Matchers::Contains;

namespace {

template <class Barrier>
void check_gradient(const Barrier& barrier, const Eigen::VectorXd& x) {
  typename Barrier::Point gradient;
  const double value = barrier.value(x, gradient);
  CHECK(value == Approx(barrier.value(typename Barrier::Point(x))).epsilon(1e-15));
  const Eigen::VectorXd numeric = sceto_test::numeric_gradient(
      [&](const Eigen::VectorXd& p) { return barrier.value(typename Barrier::Point(p)); }, x);
  CHECK(sceto_test::relative_error(Eigen::VectorXd(gradient), numeric) <= 1e-6);
}

// The analytic Hessian against central differences of the analytic gradient, and symmetric.
template <class Barrier>
void check_hessian(const Barrier& barrier, const Eigen::VectorXd& x) {
  typename Barrier::Point gradient, plain_gradient;
  typename Barrier::Hessian hessian;
  const double value = barrier.value(typename Barrier::Point(x), gradient, hessian);
  CHECK(value == barrier.value(typename Barrier::Point(x), plain_gradient));
  CHECK((gradient - plain_gradient).cwiseAbs().maxCoeff() <= 1e-14 * std::max(1.0, plain_gradient.cwiseAbs().maxCoeff()));
  const Eigen::MatrixXd numeric = sceto_test::numeric_jacobian(
      [&](const Eigen::VectorXd& p) {
        typename Barrier::Point g;
        barrier.value(typename Barrier::Point(p), g);
        return Eigen::VectorXd(g);
      },
      x);
  INFO("at " << x.transpose() << "\nanalytic\n" << hessian << "\nnumeric\n" << numeric);
  CHECK((Eigen::MatrixXd(hessian) - numeric).cwiseAbs().maxCoeff() <= 1e-5 * std::max(1.0, numeric.cwiseAbs().maxCoeff()));
  CHECK((hessian - hessian.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, hessian.cwiseAbs().maxCoeff()));
}

Eigen::Matrix2d rotation(double theta) {
  Eigen::Matrix2d r;
  r << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
  return r;
}

}  // namespace

TEST_CASE("superellipse p = 2: h = 0 on the buffered ellipse, by hand") {
  const Eigen::Vector2d center(1.0, 2.0), half(0.3, 0.5);
  const double buffer = 0.1;
  for (double theta : {0.0, M_PI / 6.0, -2.0}) {
    const sceto::SuperellipseBarrier<2> barrier(center, half, theta, 2.0, buffer, "ellipse");
    for (double a = 0.0; a < 2.0 * M_PI; a += 0.3) {
      // Semi-axes 0.4 and 0.6 along the rotated frame.
      const Eigen::Vector2d local(0.4 * std::cos(a), 0.6 * std::sin(a));
      const Eigen::Vector2d on_boundary = center + rotation(theta) * local;
      CHECK(barrier.value(on_boundary) == Approx(0.0).margin(1e-14));
      CHECK(barrier.value(center + rotation(theta) * (0.9 * local)) < 0.0);
      CHECK(barrier.value(center + rotation(theta) * (1.1 * local)) > 0.0);
    }
    CHECK(barrier.value(center) == -1.0);
  }
}

TEST_CASE("superellipse p = 4: h = 0 where the axes cross the buffered boundary") {
  const Eigen::Vector2d center(2.62, 0.08), half(0.105, 0.2);
  const double theta = -M_PI / 4.0;
  const sceto::SuperellipseBarrier<2> barrier(center, half, theta, 4.0, 0.1, "box");
  const Eigen::Matrix2d r = rotation(theta);
  const Eigen::Vector2d size = half.array() + 0.1;
  for (int axis = 0; axis < 2; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Vector2d offset = sign * size[axis] * r.col(axis);
      CHECK(barrier.value(center + offset) == Approx(0.0).margin(1e-14));
      CHECK(barrier.value(center + 0.99 * offset) < 0.0);
      CHECK(barrier.value(center + 1.01 * offset) > 0.0);
    }
  }
  // On the diagonal of the frame, |z_1| = |z_2| = 2^(-1/4) is on the boundary: box-like, beyond the ellipse.
  const Eigen::Vector2d diagonal = r * size.cwiseProduct(Eigen::Vector2d::Constant(std::pow(0.5, 0.25)));
  CHECK(barrier.value(center + diagonal) == Approx(0.0).margin(1e-14));
  // A point on the ellipse p = 2 is strictly inside the p = 4 shape.
  CHECK(barrier.value(center + r * size.cwiseProduct(Eigen::Vector2d::Constant(std::sqrt(0.5)))) < 0.0);
}

TEST_CASE("superellipse gradients match finite differences for any p >= 2 and in 3-D") {
  std::mt19937 rng(43);
  for (double p : {2.0, 3.5, 4.0, 7.0, 40.0}) {
    const sceto::SuperellipseBarrier<2> barrier(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d(0.2, 0.35), 0.7, p, 0.1);
    for (int trial = 0; trial < 10; ++trial) check_gradient(barrier, sceto_test::random_vector(rng, 2, -0.5, 2.5));
  }
  const Eigen::Matrix3d r3 = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 2.0, -1.0).normalized()).toRotationMatrix();
  const sceto::SuperellipseBarrier<3> barrier3(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(0.2, 0.3, 0.4), r3, 4.0, 0.05);
  for (int trial = 0; trial < 10; ++trial) check_gradient(barrier3, sceto_test::random_vector(rng, 3, -1.0, 2.0));
  // Rotation is honoured in 3-D: a point along the rotated first axis at the buffered extent is on the boundary.
  CHECK(barrier3.value(Eigen::Vector3d(0.0, 0.0, 1.0) + 0.25 * r3.col(0)) == Approx(0.0).margin(1e-14));
  // Large p neither overflows nor underflows far from the obstacle.
  const sceto::SuperellipseBarrier<2> sharp(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.1, 0.1), 0.0, 200.0, 0.0);
  CHECK(std::isfinite(sharp.value(Eigen::Vector2d(100.0, 90.0))));
  CHECK(sharp.value(Eigen::Vector2d(100.0, 0.0)) == Approx(999.0).epsilon(1e-12));
  // p = 2 and 4 take a direct form for 1e-60 < max |z_i| < 1e60 and the scaled one beyond, where
  // z^4 alone would overflow or underflow. Both give the norm by hand, and the same gradient at
  // every scale (the norm is homogeneous of degree 1).
  for (double p : {2.0, 4.0}) {
    const sceto::SuperellipseBarrier<2> unit(Eigen::Vector2d::Zero(), Eigen::Vector2d(1.0, 1.0), 0.0, p, 0.0);
    const double norm = std::pow(std::pow(3.0, p) + std::pow(4.0, p), 1.0 / p);
    Eigen::Vector2d reference;
    unit.value(Eigen::Vector2d(3.0, -4.0), reference);
    for (double scale : {1e-100, 1e-61, 1e-59, 1.0, 1e59, 1e61, 1e100}) {
      Eigen::Vector2d gradient;
      const double h = unit.value(Eigen::Vector2d(3.0 * scale, -4.0 * scale), gradient);
      if (scale >= 1.0) CHECK(h + 1.0 == Approx(scale * norm).epsilon(1e-14));
      CHECK((gradient - reference).cwiseAbs().maxCoeff() < 1e-15);
    }
  }
}

TEST_CASE("obstacle Hessians match finite differences of the gradients") {
  std::mt19937 rng(53);
  for (double p : {2.0, 3.5, 4.0, 7.0}) {
    const sceto::SuperellipseBarrier<2> barrier(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d(0.2, 0.35), 0.7, p, 0.1);
    for (int trial = 0; trial < 10; ++trial) check_hessian(barrier, sceto_test::random_vector(rng, 2, -0.5, 2.5));
  }
  const Eigen::Matrix3d r3 = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 2.0, -1.0).normalized()).toRotationMatrix();
  const sceto::SuperellipseBarrier<3> barrier3(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(0.2, 0.3, 0.4), r3, 4.0, 0.05);
  for (int trial = 0; trial < 10; ++trial) check_hessian(barrier3, sceto_test::random_vector(rng, 3, -1.0, 2.0));
  const sceto::DiskBarrier<2> disk(Eigen::Vector2d(1.0, 1.0), 0.3, 0.1, "post");
  for (int trial = 0; trial < 10; ++trial) check_hessian(disk, sceto_test::random_vector(rng, 2, -1.0, 3.0));
  const sceto::ObstacleBarrier<2> boxy = sceto::SuperellipseBarrier<2>(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.5, 0.2), 0.3, 4.0, 0.1);
  const sceto::ObstacleBarrier<2> round = disk;
  for (int trial = 0; trial < 10; ++trial) {
    check_hessian(boxy, sceto_test::random_vector(rng, 2, -1.0, 1.0));
    check_hessian(round, sceto_test::random_vector(rng, 2, -1.0, 3.0));
  }
  // By hand: a circle's Hessian at distance d along x is diag(0, 1 / ((r + b) d)).
  sceto::DiskBarrier<2>::Point gradient;
  sceto::DiskBarrier<2>::Hessian hessian;
  disk.value(Eigen::Vector2d(1.8, 1.0), gradient, hessian);
  CHECK(hessian(0, 0) == Approx(0.0).margin(1e-15));
  CHECK(hessian(1, 1) == Approx(1.0 / (0.4 * 0.8)).epsilon(1e-14));
  CHECK(hessian(0, 1) == Approx(0.0).margin(1e-15));
  // At the centre, where h has no derivatives, they are zero rather than NaN.
  disk.value(Eigen::Vector2d(1.0, 1.0), gradient, hessian);
  CHECK(hessian.isZero(0.0));
}

namespace {

// values() against value() at every column of points, with and without the derivatives.
template <int V>
void check_batch(const sceto::ObstacleBarrier<V>& barrier, const Eigen::Matrix<double, V, Eigen::Dynamic>& points) {
  const Eigen::Index count = points.cols();
  Eigen::RowVectorXd values(count), values_only(count);
  Eigen::Matrix<double, V, Eigen::Dynamic> gradients(V, count);
  Eigen::Matrix<double, Eigen::Dynamic, V * V> hessians(count, V * V);
  barrier.values(points, values, gradients, hessians);
  barrier.values(points, values_only, gradients.leftCols(0), hessians.topRows(0));
  Eigen::Matrix<double, V, Eigen::Dynamic> gradients_only(V, count);
  Eigen::RowVectorXd values_with_gradients(count);
  barrier.values(points, values_with_gradients, gradients_only, hessians.topRows(0));
  for (Eigen::Index c = 0; c < count; ++c) {
    CAPTURE(c);
    typename sceto::ObstacleBarrier<V>::Point gradient;
    typename sceto::ObstacleBarrier<V>::Hessian hessian;
    const double h = barrier.value(points.col(c), gradient, hessian);
    CHECK(values[c] == Approx(h).epsilon(1e-14).margin(1e-14));
    CHECK(values_only[c] == Approx(h).epsilon(1e-14).margin(1e-14));
    CHECK(values_with_gradients[c] == Approx(h).epsilon(1e-14).margin(1e-14));
    CHECK((gradients.col(c) - gradient).cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + gradient.cwiseAbs().maxCoeff()));
    CHECK((gradients_only.col(c) - gradient).cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + gradient.cwiseAbs().maxCoeff()));
    // Row c holds the point's Hessian, column-major.
    const Eigen::Matrix<double, V * V, 1> entries = hessians.row(c).transpose();
    const Eigen::Matrix<double, V, V> batch_hessian = Eigen::Map<const Eigen::Matrix<double, V, V>>(entries.data());
    CHECK((batch_hessian - hessian).cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + hessian.cwiseAbs().maxCoeff()));
  }
}

}  // namespace

// The batch form evaluates runs of eight points as arrays; the other exponents, points where
// the runs cannot (a disk's centre, a superellipse's centre) and the points left over after
// the last whole run are evaluated one by one. Either way it agrees with value().
TEST_CASE("obstacle barriers evaluate many points at once as they evaluate each") {
  std::mt19937 rng(59);
  Eigen::Matrix<double, 2, Eigen::Dynamic> points(2, 29);
  for (Eigen::Index c = 0; c < points.cols(); ++c) points.col(c) = sceto_test::random_vector(rng, 2, -1.0, 3.0);
  points.col(3) = Eigen::Vector2d(1.0, 1.0);
  points.col(20) = Eigen::Vector2d(1.0, 0.5);
  for (double p : {2.0, 3.0, 4.0, 5.5}) {
    CAPTURE(p);
    check_batch<2>(sceto::SuperellipseBarrier<2>(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d(0.2, 0.35), 0.7, p, 0.1),
                   points);
  }
  check_batch<2>(sceto::DiskBarrier<2>(Eigen::Vector2d(1.0, 1.0), 0.3, 0.1, "post"), points);
  // Far beyond the direct formula's range, where the norm is scaled.
  Eigen::Matrix<double, 2, Eigen::Dynamic> far = 1e70 * points.leftCols(8);
  check_batch<2>(sceto::SuperellipseBarrier<2>(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d(0.2, 0.35), 0.7, 4.0, 0.1), far);
  const Eigen::Matrix3d r3 = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 2.0, -1.0).normalized()).toRotationMatrix();
  Eigen::Matrix<double, 3, Eigen::Dynamic> points3(3, 17);
  for (Eigen::Index c = 0; c < points3.cols(); ++c) points3.col(c) = sceto_test::random_vector(rng, 3, -1.0, 2.0);
  check_batch<3>(sceto::SuperellipseBarrier<3>(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(0.2, 0.3, 0.4), r3, 4.0, 0.05),
                 points3);
  // No points at all.
  check_batch<2>(sceto::DiskBarrier<2>(Eigen::Vector2d(1.0, 1.0), 0.3, 0.1, "post"), points.leftCols(0));
}

// segment_minimiser() against a search on value() alone (detail::convex_minimum_on_unit_interval,
// which needs no derivative): the minimiser's value is never above that of the search's point
// nor below the search's lower bound, and where the minimum is inside the segment and the
// barrier curves along it, both find the same point.
template <class Barrier>
void check_segment_minimiser(const Barrier& barrier, const typename Barrier::Point& from,
                             const typename Barrier::Point& to) {
  using Point = typename Barrier::Point;
  const Point step = to - from;
  const auto along = [&](double s) { return barrier.value(Point(from + s * step)); };
  const double s = barrier.segment_minimiser(from, step);
  REQUIRE(s >= 0.0);
  REQUIRE(s <= 1.0);
  const sceto::detail::SegmentMinimum search = sceto::detail::convex_minimum_on_unit_interval(along);
  const double lowest = along(s), found = along(search.parameter);
  CHECK(lowest <= found + 1e-13 * (1.0 + std::abs(found)));
  // The search reports a lower bound.
  CHECK(search.value <= lowest + 1e-13 * (1.0 + std::abs(lowest)));
  if (search.parameter > 1e-6 && search.parameter < 1.0 - 1e-6 && found > -0.99) {
    CHECK(s == Approx(search.parameter).margin(1e-5));
  }
}

TEST_CASE("obstacle barriers find the lowest point of a segment") {
  std::mt19937 rng(71);
  const Eigen::Vector2d center(1.0, 0.5);
  std::vector<sceto::ObstacleBarrier<2>> obstacles;
  for (double p : {2.0, 3.0, 4.0, 5.5}) {
    obstacles.emplace_back(sceto::SuperellipseBarrier<2>(center, Eigen::Vector2d(0.2, 0.35), 0.7, p, 0.1));
  }
  obstacles.emplace_back(sceto::DiskBarrier<2>(center, 0.3, 0.1, "post"));
  for (const auto& obstacle : obstacles) {
    CAPTURE(obstacle.name());
    if (const auto* superellipse = std::get_if<sceto::SuperellipseBarrier<2>>(&obstacle.shape())) {
      CAPTURE(superellipse->exponent());
    }
    for (int trial = 0; trial < 200; ++trial) {
      CAPTURE(trial);
      check_segment_minimiser(obstacle, Eigen::Vector2d(sceto_test::random_vector(rng, 2, -1.0, 3.0)),
                              Eigen::Vector2d(sceto_test::random_vector(rng, 2, -1.0, 3.0)));
    }
    // Short steps near the boundary, as a plan's are.
    for (int trial = 0; trial < 50; ++trial) {
      CAPTURE(trial);
      const Eigen::Vector2d from = center + Eigen::Vector2d(sceto_test::random_vector(rng, 2, -0.6, 0.6));
      check_segment_minimiser(obstacle, from, Eigen::Vector2d(from + sceto_test::random_vector(rng, 2, -0.1, 0.1)));
    }
    // Through the centre, where h = -1 and the barrier has no derivative.
    const Eigen::Vector2d before = center - Eigen::Vector2d(0.3, 0.2);
    const double s = obstacle.segment_minimiser(before, Eigen::Vector2d(0.75, 0.5));
    CHECK(s == Approx(0.4).margin(1e-7));
    CHECK(obstacle.value(Eigen::Vector2d(before + s * Eigen::Vector2d(0.75, 0.5))) <= -1.0 + 1e-6);
    // A step of zero length, and a step that leads away from the obstacle.
    CHECK(obstacle.segment_minimiser(before, Eigen::Vector2d::Zero()) == 0.0);
    CHECK(obstacle.segment_minimiser(before, Eigen::Vector2d(-0.3, -0.2)) == 0.0);
    CHECK(obstacle.segment_minimiser(before, Eigen::Vector2d(0.15, 0.1)) == 1.0);
    // Far beyond the range of the coordinates' squares, and with a coordinate that is not a number.
    CHECK(obstacle.segment_minimiser(Eigen::Vector2d(1e160, 1e160), Eigen::Vector2d(-2e160, -2e160)) ==
          Approx(0.5).margin(1e-6));
    const double not_a_number = obstacle.segment_minimiser(before, Eigen::Vector2d(std::nan(""), 0.1));
    CHECK(not_a_number >= 0.0);
    CHECK(not_a_number <= 1.0);
  }
  // Far beyond the range where the powers of p = 4 are safe, and in 3-D.
  const sceto::SuperellipseBarrier<2> box(center, Eigen::Vector2d(0.2, 0.35), 0.7, 4.0, 0.1);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    check_segment_minimiser(box, Eigen::Vector2d(1e70 * sceto_test::random_vector(rng, 2, -1.0, 1.0)),
                            Eigen::Vector2d(1e70 * sceto_test::random_vector(rng, 2, -1.0, 1.0)));
  }
  const Eigen::Matrix3d r3 = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 2.0, -1.0).normalized()).toRotationMatrix();
  for (double p : {2.0, 4.0, 6.0}) {
    CAPTURE(p);
    const sceto::SuperellipseBarrier<3> solid(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(0.2, 0.3, 0.4), r3, p, 0.05);
    for (int trial = 0; trial < 100; ++trial) {
      CAPTURE(trial);
      check_segment_minimiser(solid, Eigen::Vector3d(sceto_test::random_vector(rng, 3, -1.0, 2.0)),
                              Eigen::Vector3d(sceto_test::random_vector(rng, 3, -1.0, 2.0)));
    }
  }
}

TEST_CASE("disk and separation barriers: values by hand and gradients") {
  const sceto::DiskBarrier<2> disk(Eigen::Vector2d(1.0, 1.0), 0.3, 0.1, "post");
  CHECK(disk.value(Eigen::Vector2d(1.4, 1.0)) == Approx(0.0).margin(1e-15));
  CHECK(disk.value(Eigen::Vector2d(1.0, 1.8)) == Approx(1.0).epsilon(1e-15));
  CHECK(disk.value(Eigen::Vector2d(1.0, 1.0)) == -1.0);
  std::mt19937 rng(47);
  for (int trial = 0; trial < 10; ++trial) check_gradient(disk, sceto_test::random_vector(rng, 2, -1.0, 3.0));

  const sceto::SeparationBarrier<2> separation(0.1);
  sceto::SeparationBarrier<2>::Point pair;
  pair << 0.0, 0.0, 0.06, 0.08;
  CHECK(separation.value(pair) == Approx(0.0).margin(1e-15));
  pair << 0.0, 0.0, 0.3, 0.4;
  CHECK(separation.value(pair) == Approx(4.0).epsilon(1e-15));
  for (int trial = 0; trial < 10; ++trial) check_gradient(separation, sceto_test::random_vector(rng, 4, -1.0, 1.0));
}

TEST_CASE("min and max compose barriers, with the gradient of the extreme part") {
  const sceto::DiskBarrier<2> left(Eigen::Vector2d(0.0, 0.0), 0.5, 0.0, "left");
  const sceto::SuperellipseBarrier<2> right(Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.4, 0.2), 0.3, 4.0, 0.1, "right");
  const auto both = sceto::barrier_min(left, right);
  const auto either = sceto::barrier_max(left, right);
  CHECK(both.name() == "min(left, right)");
  CHECK(either.name() == "max(left, right)");
  std::mt19937 rng(53);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d x = sceto_test::random_vector(rng, 2, -1.0, 2.0);
    CHECK(both.value(x) == std::min(left.value(x), right.value(x)));
    CHECK(either.value(x) == std::max(left.value(x), right.value(x)));
    Eigen::Vector2d g_both, g_part;
    both.value(x, g_both);
    if (left.value(x) <= right.value(x)) {
      left.value(x, g_part);
    } else {
      right.value(x, g_part);
    }
    CHECK((g_both - g_part).cwiseAbs().maxCoeff() == 0.0);
    check_gradient(both, x);
    check_gradient(either, x);
  }
  const auto nested = sceto::barrier_max(both, sceto::DiskBarrier<2>(Eigen::Vector2d(3.0, 3.0), 0.1, 0.0, "far"));
  CHECK(nested.name() == "max(min(left, right), far)");
}

TEST_CASE("invalid barrier parameters are rejected, naming the parameter") {
  using S = sceto::SuperellipseBarrier<2>;
  const Eigen::Vector2d c(0.0, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(S(c, Eigen::Vector2d(0.1, -0.2), 0.0, 4.0, 0.1, "obs_7"),
                    Contains("'obs_7'") && Contains("half_extents[1]") && Contains("-0.2"));
  CHECK_THROWS_WITH(S(c, Eigen::Vector2d(0.1, 0.2), 0.0, 1.5, 0.1, "obs_7"), Contains("exponent p") && Contains("1.5"));
  CHECK_THROWS_WITH(S(c, Eigen::Vector2d(0.1, 0.2), 0.0, 4.0, -0.1, "obs_7"), Contains("buffer"));
  CHECK_THROWS_WITH(S(Eigen::Vector2d(nan, 0.0), Eigen::Vector2d(0.1, 0.2), 0.0, 4.0, 0.1), Contains("center[0]"));
  CHECK_THROWS_WITH(S(c, Eigen::Vector2d(0.1, 0.2), nan, 4.0, 0.1, "obs_7"), Contains("'obs_7'") && Contains("theta"));
  Eigen::Matrix2d reflection;
  reflection << 1.0, 0.0, 0.0, -1.0;
  CHECK_THROWS_WITH(S(c, Eigen::Vector2d(0.1, 0.2), reflection, 4.0, 0.1), Contains("rotation"));
  CHECK_THROWS_WITH(S(c, Eigen::Vector2d(0.1, 0.2), Eigen::Matrix2d::Constant(0.5), 4.0, 0.1), Contains("rotation"));
  CHECK_THROWS_WITH(sceto::DiskBarrier<2>(c, 0.0, 0.1, "post"), Contains("'post'") && Contains("radius"));
  // Positive but too small to evaluate: h scales positions by the inverse size.
  CHECK_THROWS_WITH(S(c, Eigen::Vector2d(0.1, 1e-320), 0.0, 4.0, 0.0, "speck"),
                    Contains("'speck'") && Contains("half_extents[1] + buffer must be at least 1e-09"));
  CHECK_THROWS_WITH(sceto::DiskBarrier<2>(c, 1e-300, 0.0, "dust"), Contains("'dust'") && Contains("radius + buffer"));
  CHECK(sceto::DiskBarrier<2>(c, 1e-300, sceto::minimum_obstacle_size, "dust").value(Eigen::Vector2d(1.0, 0.0)) > 0.0);
  CHECK_THROWS_WITH(sceto::SeparationBarrier<2>(-1.0), Contains("minimum_distance"));
}

TEST_CASE("the DCBF rate gamma must lie in (0, 1]") {
  CHECK_THROWS_WITH(sceto::Dcbf(0.0), Contains("gamma") && Contains("(0, 1]") && Contains("got 0"));
  CHECK_THROWS_WITH(sceto::Dcbf(1.5), Contains("gamma") && Contains("1.5"));
  CHECK_THROWS_AS(sceto::Dcbf(std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(sceto::Dcbf(-0.2), std::invalid_argument);
  CHECK(sceto::Dcbf(1.0).gamma() == 1.0);
  const sceto::Dcbf dcbf(0.2);
  CHECK(dcbf.margin(0.5, 0.45) == Approx(0.45 - 0.8 * 0.5));
}

TEST_CASE("DCBF margins and their gradients in (x, u) for every model") {
  const sceto::Dcbf dcbf(0.2);
  const sceto::SuperellipseBarrier<2> obstacle(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(0.2, 0.1), 0.4, 4.0, 0.1);
  std::mt19937 rng(59);
  const auto check_model = [&](const auto& model) {
    using Model = std::decay_t<decltype(model)>;
    using State = typename Model::State;
    using Control = typename Model::Control;
    for (int trial = 0; trial < 10; ++trial) {
      const State x = sceto_test::random_vector(rng, Model::state_dim, -0.5, 2.5);
      const Control u = sceto_test::random_vector(rng, Model::control_dim, -2.0, 2.0);
      Eigen::Matrix<double, Model::state_dim, 1> gx;
      Eigen::Matrix<double, Model::control_dim, 1> gu;
      const double margin = dcbf.margin(obstacle, model, x, u, &gx, &gu);
      const double by_hand = obstacle.value(model.step(x, u).template head<2>()) - 0.8 * obstacle.value(x.template head<2>());
      CHECK(margin == Approx(by_hand).epsilon(1e-14));
      CHECK(dcbf.margin(obstacle, model, x, u) == margin);
      const Eigen::VectorXd nx = sceto_test::numeric_gradient(
          [&](const Eigen::VectorXd& s) { return dcbf.margin(obstacle, model, State(s), u); }, x);
      const Eigen::VectorXd nu = sceto_test::numeric_gradient(
          [&](const Eigen::VectorXd& v) { return dcbf.margin(obstacle, model, x, Control(v)); }, u);
      CHECK(sceto_test::relative_error(Eigen::VectorXd(gx), nx) <= 1e-6);
      CHECK(sceto_test::relative_error(Eigen::VectorXd(gu), nu) <= 1e-6);
    }
  };
  check_model(sceto::SingleIntegrator<2>(0.1));
  check_model(sceto::DoubleIntegrator<2>(0.1));
  check_model(sceto::Unicycle(0.1));
}

TEST_CASE("pairwise separation DCBF and its gradients for both robots") {
  const sceto::Dcbf dcbf(0.3);
  const sceto::SeparationBarrier<2> separation(0.1);
  const sceto::DoubleIntegrator<2> model(0.1);
  using State = sceto::DoubleIntegrator<2>::State;
  using Control = sceto::DoubleIntegrator<2>::Control;
  std::mt19937 rng(61);
  for (int trial = 0; trial < 10; ++trial) {
    const State xi = sceto_test::random_vector(rng, 4, -1.0, 1.0), xj = sceto_test::random_vector(rng, 4, -1.0, 1.0);
    const Control ui = sceto_test::random_vector(rng, 2, -1.0, 1.0), uj = sceto_test::random_vector(rng, 2, -1.0, 1.0);
    State gxi, gxj;
    Control gui, guj;
    const double margin = dcbf.margin(separation, model, xi, ui, xj, uj, &gxi, &gui, &gxj, &guj);
    const auto h = [&](const State& a, const State& b) {
      sceto::SeparationBarrier<2>::Point p;
      p << a.head<2>(), b.head<2>();
      return separation.value(p);
    };
    CHECK(margin == Approx(h(model.step(xi, ui), model.step(xj, uj)) - 0.7 * h(xi, xj)).epsilon(1e-14));
    const auto f = [&](const State& a, const Control& ua, const State& b, const Control& ub) {
      return dcbf.margin(separation, model, a, ua, b, ub);
    };
    CHECK(sceto_test::relative_error(Eigen::VectorXd(gxi), sceto_test::numeric_gradient([&](const Eigen::VectorXd& s) { return f(State(s), ui, xj, uj); }, xi)) <= 1e-6);
    CHECK(sceto_test::relative_error(Eigen::VectorXd(gxj), sceto_test::numeric_gradient([&](const Eigen::VectorXd& s) { return f(xi, ui, State(s), uj); }, xj)) <= 1e-6);
    CHECK(sceto_test::relative_error(Eigen::VectorXd(gui), sceto_test::numeric_gradient([&](const Eigen::VectorXd& v) { return f(xi, Control(v), xj, uj); }, ui)) <= 1e-6);
    CHECK(sceto_test::relative_error(Eigen::VectorXd(guj), sceto_test::numeric_gradient([&](const Eigen::VectorXd& v) { return f(xi, ui, xj, Control(v)); }, uj)) <= 1e-6);
  }
}

TEST_CASE("a rescaled barrier takes the same values at the rescaled points") {
  // Lengths in millimetres (unit 1e-3) and in units of 250 m.
  const sceto::SuperellipseBarrier<2> box({1.2, -0.4}, {0.3, 0.1}, 0.7, 4.0, 0.1, "box");
  const sceto::DiskBarrier<2> post({0.5, 0.5}, 0.2, 0.05, "post");
  const sceto::SeparationBarrier<2> apart(0.1);
  std::mt19937 random(4);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  for (const double unit : {1e-3, 250.0}) {
    const auto box_scaled = box.rescaled(unit);
    const sceto::ObstacleBarrier<2> post_scaled = sceto::ObstacleBarrier<2>(post).rescaled(unit);
    const auto apart_scaled = apart.rescaled(unit);
    CHECK(box_scaled.name() == "box");
    CHECK(box_scaled.lipschitz_constant() == Approx(unit * box.lipschitz_constant()).epsilon(1e-14));
    CHECK(apart_scaled.minimum_distance() == Approx(0.1 / unit).epsilon(1e-15));
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector2d x(coordinate(random), coordinate(random)), y(coordinate(random), coordinate(random));
      Eigen::Vector2d gradient, scaled_gradient;
      const double h = box.value(x, gradient);
      CHECK(box_scaled.value(Eigen::Vector2d(x / unit), scaled_gradient) == Approx(h).epsilon(1e-12).margin(1e-13));
      CHECK((scaled_gradient - unit * gradient).norm() <= 1e-12 * unit * gradient.norm());
      CHECK(post_scaled.value(Eigen::Vector2d(x / unit)) == Approx(post.value(x)).epsilon(1e-12).margin(1e-13));
      Eigen::Vector4d pair;
      pair << x, y;
      CHECK(apart_scaled.value(Eigen::Vector4d(pair / unit)) == Approx(apart.value(pair)).epsilon(1e-12).margin(1e-13));
    }
  }
  // In place, the same.
  sceto::SuperellipseBarrier<2> in_place = box;
  in_place.rescale(1e-3);
  CHECK(in_place.center() == box.rescaled(1e-3).center());
  CHECK(in_place.value(Eigen::Vector2d(1000.0, 0.0)) == box.rescaled(1e-3).value(Eigen::Vector2d(1000.0, 0.0)));
  CHECK_THROWS_WITH(box.rescaled(0.0), Contains("length_unit must be positive and finite, got 0"));
  CHECK_THROWS_WITH(post.rescaled(std::numeric_limits<double>::infinity()), Contains("length_unit"));
}
