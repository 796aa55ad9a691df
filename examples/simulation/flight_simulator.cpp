#include "flight_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <mujoco/mujoco.h>

namespace sceto_examples {

struct FlightSimulator::MujocoHandles {
  mjModel* model = nullptr;
  int drone_body = -1;
  int drone_geom = -1;
  ~MujocoHandles() {
    if (model != nullptr) mj_deleteModel(model);
  }
};

namespace {

mjModel* compile_model(const std::string& xml) {
  // The model is compiled from memory through MuJoCo's virtual file system; the structure
  // holds thousands of file slots, so it lives on the heap.
  auto files = std::make_unique<mjVFS>();
  mj_defaultVFS(files.get());
  const char* name = "crazyflie_world.xml";
  if (mj_makeEmptyFileVFS(files.get(), name, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo: cannot hold the world model in memory");
  }
  std::memcpy(files->filedata[mj_findFileVFS(files.get(), name)], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML(name, files.get(), error, sizeof error);
  mj_deleteVFS(files.get());
  if (model == nullptr) throw std::runtime_error(std::string("MuJoCo rejected the world model: ") + error);
  return model;
}

struct DataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};
using DataPointer = std::unique_ptr<mjData, DataDeleter>;

}  // namespace

FlightSimulator::FlightSimulator(const Vec2& workspace_lower, const Vec2& workspace_upper,
                                 const std::vector<ObstacleSpec>& obstacles, const CrazyflieParameters& drone,
                                 const FlightSettings& settings)
    : lower_(workspace_lower),
      upper_(workspace_upper),
      drone_(drone),
      settings_(settings),
      solids_(obstacle_solids(obstacles, settings.world.obstacle_height)),
      mujoco_(std::make_unique<MujocoHandles>()) {
  const double control_period = 1.0 / settings.control_rate;
  const double ratio = control_period / settings.world.timestep;
  steps_per_control_ = static_cast<int>(std::lround(ratio));
  if (steps_per_control_ < 1 || std::abs(ratio - steps_per_control_) > 1e-9 * ratio) {
    throw std::invalid_argument("the control period must be a whole number of physics timesteps");
  }
  if (!(settings.time_scale >= 1.0 && settings.time_scale <= 100.0)) {
    throw std::invalid_argument("the time scale must lie in [1, 100], got " + detail::format(settings.time_scale));
  }
  mujoco_->model = compile_model(crazyflie_world_mjcf(drone_, solids_, settings_.world, 0.0, 0.0, 0.0));
  mujoco_->drone_body = mj_name2id(mujoco_->model, mjOBJ_BODY, drone_body_name());
  mujoco_->drone_geom = mj_name2id(mujoco_->model, mjOBJ_GEOM, drone_geom_name());
}

FlightSimulator::~FlightSimulator() = default;

double FlightSimulator::model_mass() const {
  const mjModel* model = mujoco_->model;
  double mass = 0.0;
  for (int body = 0; body < model->nbody; ++body) mass += model->body_mass[body];
  return mass;
}

double FlightSimulator::vertical_acceleration_at(double rpm) const {
  const mjModel* model = mujoco_->model;
  DataPointer data(mj_makeData(model));
  data->qpos[2] = settings_.altitude;
  for (int i = 0; i < model->nu; ++i) data->ctrl[i] = drone_.rotor_thrust(rpm);
  mj_forward(model, data.get());
  return data->qacc[2];
}

FlightRecord FlightSimulator::fly(const Eigen::Matrix3Xd& setpoints, double period, double duration,
                                  const Eigen::Matrix3Xd& velocities) const {
  if (setpoints.cols() < 1) throw std::invalid_argument("a flight needs at least one setpoint");
  if (velocities.cols() != 0 && velocities.cols() != setpoints.cols()) {
    throw std::invalid_argument("a flight needs one target velocity per setpoint, or none");
  }
  if (!(period > 0.0) || !(duration >= 0.0)) throw std::invalid_argument("a flight needs a positive setpoint period");
  const mjModel* model = mujoco_->model;
  DataPointer data(mj_makeData(model));
  // The free joint's coordinates: position, then the unit quaternion (w, x, y, z).
  for (int i = 0; i < 3; ++i) data->qpos[i] = setpoints(i, 0);
  const double hover_thrust = drone_.rotor_thrust(drone_.hover_rpm());
  for (int i = 0; i < model->nu; ++i) data->ctrl[i] = hover_thrust;
  mj_forward(model, data.get());

  DslPidController controller(drone_, settings_.gains);
  const double timestep = model->opt.timestep;
  const double control_period = timestep * steps_per_control_;
  const long steps = std::lround(duration / timestep);
  const double radius = drone_.collision_radius();
  const Eigen::Index last = setpoints.cols() - 1;

  FlightRecord record;
  record.min_clearance_per_obstacle.assign(solids_.size(), std::numeric_limits<double>::infinity());
  record.positions.resize(3, steps / steps_per_control_ + 2);
  Eigen::Index recorded = 0;
  const auto position = [&]() { return Eigen::Vector3d(data->qpos[0], data->qpos[1], data->qpos[2]); };
  const auto reference = [&](double t) -> Eigen::Vector3d {
    const double s = t / period;
    const Eigen::Index k = std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(s)), last);
    if (k >= last) return setpoints.col(last);
    const double f = s - static_cast<double>(k);
    return (1.0 - f) * setpoints.col(k) + f * setpoints.col(k + 1);
  };

  for (long step = 0;; ++step) {
    const double t = static_cast<double>(step) * timestep;
    const Eigen::Vector3d p = position();
    for (std::size_t i = 0; i < solids_.size(); ++i) {
      record.min_clearance_per_obstacle[i] =
          std::min(record.min_clearance_per_obstacle[i], solids_[i].distance(p.x(), p.y(), p.z()) - radius);
    }
    record.max_tracking_error = std::max(record.max_tracking_error, (p - reference(t)).norm());
    if (!record.collision) {
      for (int c = 0; c < data->ncon; ++c) {
        const mjContact& contact = data->contact[c];
        if (contact.geom1 != mujoco_->drone_geom && contact.geom2 != mujoco_->drone_geom) continue;
        const int other = contact.geom1 == mujoco_->drone_geom ? contact.geom2 : contact.geom1;
        record.collision = true;
        const char* name = mj_id2name(model, mjOBJ_GEOM, other);
        record.collision_with = name != nullptr ? name : "geom " + std::to_string(other);
        break;
      }
      if (!record.collision && (p.x() < lower_[0] || p.x() > upper_[0] || p.y() < lower_[1] || p.y() > upper_[1])) {
        record.collision = record.left_workspace = true;
        record.collision_with = "workspace boundary";
      }
      if (record.collision) {
        record.collision_time = t;
        record.collision_position = p;
      }
    }
    if (step % steps_per_control_ == 0) {
      if (recorded < record.positions.cols()) {
        record.times.push_back(t);
        record.positions.col(recorded++) = p;
      }
    }
    if (record.collision || step >= steps) {
      record.duration = t;
      break;
    }
    if (step % steps_per_control_ == 0) {
      // The setpoint in force: the latest whose time has come (with a margin for rounding).
      const Eigen::Index k = std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(t / period + 1e-9)), last);
      DroneState state;
      state.position = p;
      state.velocity = Eigen::Vector3d(data->qvel[0], data->qvel[1], data->qvel[2]);
      state.attitude = Eigen::Quaterniond(data->qpos[3], data->qpos[4], data->qpos[5], data->qpos[6]);
      const Eigen::Vector3d velocity = velocities.cols() > 0 ? Eigen::Vector3d(velocities.col(k)) : Eigen::Vector3d::Zero();
      const Eigen::Vector4d rpm = controller.rotor_rpm(control_period, state, setpoints.col(k), velocity);
      for (int i = 0; i < 4; ++i) data->ctrl[i] = drone_.rotor_thrust(rpm(i));
    }
    mj_step(model, data.get());
  }
  record.positions.conservativeResize(3, recorded);
  record.min_clearance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    if (record.min_clearance_per_obstacle[i] < record.min_clearance) {
      record.min_clearance = record.min_clearance_per_obstacle[i];
      record.closest_obstacle = solids_[i].name;
    }
  }
  return record;
}

FlightRecord FlightSimulator::fly_plan(const Eigen::Matrix2Xd& positions, double dt) const {
  Eigen::Matrix3Xd setpoints(3, positions.cols());
  setpoints.topRows<2>() = positions;
  setpoints.row(2).setConstant(settings_.altitude);
  const double period = dt * settings_.time_scale;
  const double duration =
      static_cast<double>(std::max<Eigen::Index>(positions.cols() - 1, 0)) * period + settings_.hold_time;
  Eigen::Matrix3Xd velocities;
  if (settings_.velocity_feedforward) {
    velocities = Eigen::Matrix3Xd::Zero(3, positions.cols());
    for (Eigen::Index t = 0; t + 1 < positions.cols(); ++t) {
      velocities.col(t).head<2>() = (positions.col(t + 1) - positions.col(t)) / period;
    }
  }
  return fly(setpoints, period, duration, velocities);
}

}  // namespace sceto_examples
