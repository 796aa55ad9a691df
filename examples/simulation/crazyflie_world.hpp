#pragma once

// The MuJoCo world of a flight: a Crazyflie 2.x over a scenario's workspace with its obstacles
// as extruded solids of their true (unbuffered) shapes, written as MJCF text.
//
// The drone is one rigid body with a free joint, its mass and principal inertia, and four
// rotor sites at the rotor positions. Each rotor is an actuator on its site whose control is
// that rotor's thrust kf * rpm^2 (N) along the body's z axis, applied at the rotor, with the
// rotor's reaction torque km * rpm^2 about z through the gear ratio km / kf, signed by the spin
// direction. The collision geometry is a sphere of radius arm length + propeller radius.
// Obstacles are boxes for p = 4 superellipses (with their rotation) and cylinders for round
// ones (p = 2 with equal half extents, or disks), from the floor up to obstacle_height.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../json_reader.hpp"
#include "../scenario.hpp"
#include "../svg.hpp"
#include "crazyflie_parameters.hpp"

namespace sceto_examples {

struct WorldSettings {
  double timestep = 1.0 / 240.0;  // physics rate of the paper's simulator
  double obstacle_height = 1.0;   // m
};

// A solid the drone must not touch, in the geometry MuJoCo collides and the clearance uses.
struct ObstacleSolid {
  enum class Kind { box, cylinder };
  std::string name;
  Kind kind = Kind::box;
  double centre_x = 0.0, centre_y = 0.0;
  double half_x = 0.0, half_y = 0.0;  // box half extents, or the cylinder's radius in half_x
  double theta = 0.0;                 // box rotation about z, radians
  double height = 1.0;                // from the floor up

  // Distance from a point to the solid, 0 inside it.
  double distance(double x, double y, double z) const {
    const double dx = x - centre_x, dy = y - centre_y;
    double horizontal = 0.0;
    if (kind == Kind::box) {
      const double c = std::cos(theta), s = std::sin(theta);
      const double u = std::abs(c * dx + s * dy) - half_x, v = std::abs(-s * dx + c * dy) - half_y;
      horizontal = std::hypot(std::max(u, 0.0), std::max(v, 0.0));
    } else {
      horizontal = std::max(std::hypot(dx, dy) - half_x, 0.0);
    }
    const double vertical = z < 0.0 ? -z : z > height ? z - height : 0.0;
    return std::hypot(horizontal, vertical);
  }
};

// The scenario's obstacles as solids; throws InputError for a shape with no solid here (a
// superellipse other than p = 4, or an elliptic p = 2).
inline std::vector<ObstacleSolid> obstacle_solids(const std::vector<ObstacleSpec>& obstacles, double height) {
  std::vector<ObstacleSolid> solids;
  for (const auto& obstacle : obstacles) {
    ObstacleSolid solid;
    solid.name = obstacle.name;
    solid.centre_x = obstacle.centre[0];
    solid.centre_y = obstacle.centre[1];
    solid.height = height;
    if (obstacle.shape == ObstacleShape::disk) {
      solid.kind = ObstacleSolid::Kind::cylinder;
      solid.half_x = solid.half_y = obstacle.radius;
    } else if (obstacle.p == 4.0) {
      solid.kind = ObstacleSolid::Kind::box;
      solid.half_x = obstacle.half_extents[0];
      solid.half_y = obstacle.half_extents[1];
      solid.theta = obstacle.theta;
    } else if (obstacle.p == 2.0 && obstacle.half_extents[0] == obstacle.half_extents[1]) {
      solid.kind = ObstacleSolid::Kind::cylinder;
      solid.half_x = solid.half_y = obstacle.half_extents[0];
    } else {
      char message[160];
      std::snprintf(message, sizeof message, "obstacle '%s': the simulation has boxes (p = 4) and round cylinders only, "
                    "not p = %g with half extents %g and %g", obstacle.name.c_str(), obstacle.p,
                    obstacle.half_extents[0], obstacle.half_extents[1]);
      throw InputError(message);
    }
    solids.push_back(solid);
  }
  return solids;
}

// The smallest clearance between a sphere of the given radius moved along the straight
// segments through positions (2 x T) at height z and the solids: what a perfectly tracked
// plan would keep. Each segment is checked at samples_per_segment + 1 points.
inline double path_clearance(const std::vector<ObstacleSolid>& solids, double radius, const Eigen::Matrix2Xd& positions,
                             double z, int samples_per_segment = 50) {
  double clearance = std::numeric_limits<double>::infinity();
  for (Eigen::Index t = 0; t + 1 < positions.cols(); ++t) {
    for (int i = 0; i <= samples_per_segment; ++i) {
      const double f = static_cast<double>(i) / samples_per_segment;
      const Eigen::Vector2d p = (1.0 - f) * positions.col(t) + f * positions.col(t + 1);
      for (const auto& solid : solids) clearance = std::min(clearance, solid.distance(p.x(), p.y(), z) - radius);
    }
  }
  return clearance;
}

namespace detail {

inline std::string mjcf_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

inline std::string mjcf_numbers(std::initializer_list<double> values) {
  std::string text;
  for (double value : values) text += (text.empty() ? "" : " ") + mjcf_number(value);
  return text;
}

}  // namespace detail

// Names the simulator looks up in the compiled model.
inline const char* drone_body_name() { return "crazyflie"; }
inline const char* drone_geom_name() { return "crazyflie_hull"; }

// The MJCF text of the world with the drone starting at rest at (x, y, z).
inline std::string crazyflie_world_mjcf(const CrazyflieParameters& drone, const std::vector<ObstacleSolid>& solids,
                                        const WorldSettings& settings, double x, double y, double z) {
  using detail::mjcf_number;
  using detail::mjcf_numbers;
  std::string xml = "<mujoco model=\"crazyflie over sceto scenario\">\n";
  xml += "  <compiler angle=\"radian\"/>\n";
  xml += "  <option timestep=\"" + mjcf_number(settings.timestep) + "\" gravity=\"" +
         mjcf_numbers({0.0, 0.0, -drone.gravity}) + "\"/>\n";
  xml += "  <worldbody>\n";
  // Obstacles collide with the drone (contype 1 meets conaffinity 1) but not with each other.
  for (const auto& solid : solids) {
    const double half_height = 0.5 * solid.height;
    if (solid.kind == ObstacleSolid::Kind::box) {
      xml += "    <geom name=\"" + xml_escape(solid.name) + "\" type=\"box\" pos=\"" +
             mjcf_numbers({solid.centre_x, solid.centre_y, half_height}) + "\" size=\"" +
             mjcf_numbers({solid.half_x, solid.half_y, half_height}) + "\" euler=\"" +
             mjcf_numbers({0.0, 0.0, solid.theta}) + "\" contype=\"1\" conaffinity=\"2\"/>\n";
    } else {
      xml += "    <geom name=\"" + xml_escape(solid.name) + "\" type=\"cylinder\" pos=\"" +
             mjcf_numbers({solid.centre_x, solid.centre_y, half_height}) + "\" size=\"" +
             mjcf_numbers({solid.half_x, half_height}) + "\" contype=\"1\" conaffinity=\"2\"/>\n";
    }
  }
  xml += "    <body name=\"" + std::string(drone_body_name()) + "\" pos=\"" + mjcf_numbers({x, y, z}) + "\">\n";
  xml += "      <freejoint/>\n";
  xml += "      <inertial pos=\"0 0 0\" mass=\"" + mjcf_number(drone.mass) + "\" diaginertia=\"" +
         mjcf_numbers({drone.inertia[0], drone.inertia[1], drone.inertia[2]}) + "\"/>\n";
  xml += "      <geom name=\"" + std::string(drone_geom_name()) + "\" type=\"sphere\" size=\"" +
         mjcf_number(drone.collision_radius()) + "\" contype=\"2\" conaffinity=\"1\" mass=\"0\"/>\n";
  for (std::size_t i = 0; i < 4; ++i) {
    xml += "      <site name=\"rotor_" + std::to_string(i) + "\" pos=\"" +
           mjcf_numbers({drone.rotor_positions[i][0], drone.rotor_positions[i][1], 0.0}) + "\"/>\n";
  }
  xml += "    </body>\n";
  xml += "  </worldbody>\n";
  xml += "  <actuator>\n";
  const double torque_per_thrust = drone.torque_coefficient / drone.thrust_coefficient;
  for (std::size_t i = 0; i < 4; ++i) {
    xml += "    <motor name=\"rotor_" + std::to_string(i) + "\" site=\"rotor_" + std::to_string(i) + "\" gear=\"" +
           mjcf_numbers({0.0, 0.0, 1.0, 0.0, 0.0, drone.rotor_yaw_signs[i] * torque_per_thrust}) +
           "\" ctrllimited=\"true\" ctrlrange=\"" + mjcf_numbers({0.0, drone.max_rotor_thrust()}) + "\"/>\n";
  }
  xml += "  </actuator>\n";
  xml += "</mujoco>\n";
  return xml;
}

}  // namespace sceto_examples
