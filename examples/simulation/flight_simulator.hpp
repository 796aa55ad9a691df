#pragma once

// Flies a Crazyflie in MuJoCo through a sequence of position setpoints with the DSL PID
// controller, as the SC-ETO paper's simulator did (Lerch, Dong, Abraham, ICRA 2023): physics at
// 240 Hz, control at 48 Hz, each setpoint held until the next (plans at 10 Hz, as on the
// hardware). A flight ends at its duration, or at the first collision: a MuJoCo contact
// between the drone and an obstacle, or the drone's centre leaving the workspace.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../scenario.hpp"
#include "crazyflie_parameters.hpp"
#include "crazyflie_world.hpp"
#include "dsl_pid_controller.hpp"

namespace sceto_examples {

struct FlightSettings {
  double control_rate = 48.0;  // Hz; the physics timestep must divide its period
  double altitude = 0.4;       // m, where the plan is flown
  double hold_time = 2.0;      // s at the last setpoint after a plan
  // Whether a plan's setpoints carry its velocity (the step to the next sample over dt) for the
  // controller's velocity term, or only positions, as position setpoints on the hardware do.
  bool velocity_feedforward = false;
  // How many times slower than planned a plan is flown: each sample is the setpoint for
  // time_scale * dt. 1 flies the plan at its own speed, as the paper did; larger values are a
  // diagnostic of how much of a failure is tracking lag.
  double time_scale = 1.0;
  WorldSettings world;
  DslPidGains gains;
};

struct FlightRecord {
  bool collision = false;          // a contact with an obstacle, or the workspace left
  bool left_workspace = false;
  std::string collision_with;      // the obstacle's name, or "workspace boundary"
  double collision_time = 0.0;     // s, when collision is true
  Eigen::Vector3d collision_position = Eigen::Vector3d::Zero();
  double duration = 0.0;           // s flown
  // Smallest distance between the drone's collision sphere and each obstacle's solid over the
  // flight (negative when they overlap), and the smallest of them.
  std::vector<double> min_clearance_per_obstacle;
  double min_clearance = 0.0;
  std::string closest_obstacle;
  // Largest distance between the drone and the setpoints' piecewise-linear path at the same time.
  double max_tracking_error = 0.0;
  // The drone's position at every control step, and the times.
  std::vector<double> times;
  Eigen::Matrix3Xd positions;
};

class FlightSimulator {
 public:
  // Throws InputError for obstacles the world cannot build, std::runtime_error when MuJoCo
  // rejects the model.
  FlightSimulator(const Vec2& workspace_lower, const Vec2& workspace_upper, const std::vector<ObstacleSpec>& obstacles,
                  const CrazyflieParameters& drone = {}, const FlightSettings& settings = {});
  ~FlightSimulator();
  FlightSimulator(const FlightSimulator&) = delete;
  FlightSimulator& operator=(const FlightSimulator&) = delete;

  // Starts at rest at the first setpoint with the rotors at hover speed; setpoint k is the
  // target from k * period on, the last one until duration. velocities is empty (a zero target
  // velocity) or holds one target velocity per setpoint.
  FlightRecord fly(const Eigen::Matrix3Xd& setpoints, double period, double duration,
                   const Eigen::Matrix3Xd& velocities = Eigen::Matrix3Xd()) const;

  // A plan's positions (2 x T, sampled every dt) flown at the settings' altitude and time
  // scale, then held for the hold time; with velocities when the settings ask for them.
  FlightRecord fly_plan(const Eigen::Matrix2Xd& positions, double dt) const;

  const CrazyflieParameters& drone() const { return drone_; }
  const FlightSettings& settings() const { return settings_; }
  const std::vector<ObstacleSolid>& solids() const { return solids_; }
  // The compiled model's total mass, and its vertical acceleration with every rotor at rpm
  // while at rest (0 at the hover speed).
  double model_mass() const;
  double vertical_acceleration_at(double rpm) const;

 private:
  struct MujocoHandles;
  Vec2 lower_;
  Vec2 upper_;
  CrazyflieParameters drone_;
  FlightSettings settings_;
  std::vector<ObstacleSolid> solids_;
  std::unique_ptr<MujocoHandles> mujoco_;
  int steps_per_control_ = 5;
};

}  // namespace sceto_examples
