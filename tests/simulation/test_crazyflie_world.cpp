#include <catch2/catch.hpp>

#include <random>

#include "simulation/crazyflie_world.hpp"

using sceto_examples::ObstacleShape;
using sceto_examples::ObstacleSolid;
using sceto_examples::ObstacleSpec;

namespace {

ObstacleSpec superellipse(double p, double half_x, double half_y, double theta = 0.0) {
  ObstacleSpec obstacle;
  obstacle.name = "block";
  obstacle.centre = {1.0, 2.0};
  obstacle.half_extents = {half_x, half_y};
  obstacle.theta = theta;
  obstacle.p = p;
  return obstacle;
}

}  // namespace

TEST_CASE("p = 4 obstacles become boxes, round ones cylinders, with their true extents") {
  ObstacleSpec disk;
  disk.name = "post";
  disk.shape = ObstacleShape::disk;
  disk.centre = {3.0, 0.0};
  disk.radius = 0.2;
  const auto solids = sceto_examples::obstacle_solids({superellipse(4, 0.3, 0.1, 0.5), superellipse(2, 0.15, 0.15), disk}, 1.0);
  REQUIRE(solids.size() == 3);
  CHECK(solids[0].kind == ObstacleSolid::Kind::box);
  CHECK(solids[0].half_x == 0.3);
  CHECK(solids[0].half_y == 0.1);
  CHECK(solids[0].theta == 0.5);
  CHECK(solids[1].kind == ObstacleSolid::Kind::cylinder);
  CHECK(solids[1].half_x == 0.15);
  CHECK(solids[2].kind == ObstacleSolid::Kind::cylinder);
  CHECK(solids[2].half_x == 0.2);
  CHECK(solids[2].name == "post");
}

TEST_CASE("shapes without a solid are refused by name") {
  CHECK_THROWS_WITH(sceto_examples::obstacle_solids({superellipse(6, 0.3, 0.1)}, 1.0),
                    Catch::Matchers::Contains("obstacle 'block'") && Catch::Matchers::Contains("p = 6"));
  CHECK_THROWS_WITH(sceto_examples::obstacle_solids({superellipse(2, 0.3, 0.1)}, 1.0),
                    Catch::Matchers::Contains("obstacle 'block'"));
}

TEST_CASE("a rotated box's distance matches a brute-force search over its surface") {
  const ObstacleSolid box = sceto_examples::obstacle_solids({superellipse(4, 0.3, 0.1, 0.7)}, 1.0)[0];
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  const double c = std::cos(0.7), s = std::sin(0.7);
  for (int trial = 0; trial < 50; ++trial) {
    const double x = 1.0 + coordinate(rng), y = 2.0 + coordinate(rng), z = 0.4;
    // The box's footprint, sampled finely: corners and edges in its own frame.
    double nearest = 1e9;
    bool inside = std::abs(c * (x - 1.0) + s * (y - 2.0)) <= 0.3 && std::abs(-s * (x - 1.0) + c * (y - 2.0)) <= 0.1;
    for (int i = 0; i <= 2000; ++i) {
      const double f = -1.0 + 2.0 * i / 2000.0;
      for (const auto& local : {std::array<double, 2>{0.3 * f, 0.1}, {0.3 * f, -0.1}, {0.3, 0.1 * f}, {-0.3, 0.1 * f}}) {
        const double px = 1.0 + c * local[0] - s * local[1], py = 2.0 + s * local[0] + c * local[1];
        nearest = std::min(nearest, std::hypot(x - px, y - py));
      }
    }
    CHECK(box.distance(x, y, z) == Approx(inside ? 0.0 : nearest).margin(5e-4));
  }
  CHECK(box.distance(1.0, 2.0, 1.5) == Approx(0.5));  // above the top
}

TEST_CASE("the world's MJCF names the drone, its four rotors and every obstacle") {
  const sceto_examples::CrazyflieParameters drone;
  const auto solids = sceto_examples::obstacle_solids({superellipse(4, 0.3, 0.1)}, 1.0);
  const std::string xml = sceto_examples::crazyflie_world_mjcf(drone, solids, {}, 0.5, 0.5, 0.4);
  CHECK_THAT(xml, Catch::Matchers::Contains("<geom name=\"block\" type=\"box\""));
  CHECK_THAT(xml, Catch::Matchers::Contains("<body name=\"crazyflie\" pos=\"0.5 0.5 0.40000000000000002\">"));
  CHECK_THAT(xml, Catch::Matchers::Contains("mass=\"0.027000000000000000\"") || Catch::Matchers::Contains("mass=\"0.027"));
  for (int i = 0; i < 4; ++i) CHECK_THAT(xml, Catch::Matchers::Contains("<motor name=\"rotor_" + std::to_string(i)));
  CHECK_THAT(xml, Catch::Matchers::Contains("timestep=\"0.0041666666666666666\""));
}

TEST_CASE("a path's clearance is the nearest approach of the sphere along its segments") {
  const auto solids = sceto_examples::obstacle_solids({superellipse(4, 0.2, 0.2)}, 1.0);  // centre (1, 2)
  // Rows are x and y: beside runs along y = 1.7, 0.1 m below the face at y = 1.8; through
  // cuts diagonally across the box between two samples that are both clear of it.
  Eigen::Matrix2Xd beside(2, 2), through(2, 2);
  beside << 0.0, 2.0, 1.7, 1.7;
  through << 0.5, 1.5, 1.5, 2.5;
  CHECK(sceto_examples::path_clearance(solids, 0.05, beside, 0.4) == Approx(0.1 - 0.05).margin(1e-9));
  CHECK(sceto_examples::path_clearance(solids, 0.05, through, 0.4) < 0.0);
  for (const auto& sample : {Eigen::Vector2d(0.5, 1.5), Eigen::Vector2d(1.5, 2.5)}) {
    CHECK(solids[0].distance(sample.x(), sample.y(), 0.4) > 0.05);  // every sample is clear
  }
}
