#pragma once
/// \file control/setup.hpp
/// From a config to the loop's parts and the kinematic engine's options, for either model: what `snakecpp
/// simulate`, `snake-controller` and the bindings build their loops from, so that every entry point makes the
/// same loop from the same file.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("examples/handcart.toml");
///     if (cfg.is_spatial()) {
///       snakecpp::ControlLoop<snakecpp::spatial::SpatialModeld> loop(snakecpp::spatial_loop_spec(cfg));
///     } else {
///       snakecpp::ControlLoop<snakecpp::PlanarModeld> loop(snakecpp::planar_loop_spec(cfg));
///     }
///     auto options = snakecpp::kinematic_engine_options(cfg);   // [mocap] noise, latency, seed; [engine] ...
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/control/kinematic_engine.hpp"
#include "snakecpp/control/loop.hpp"
#include "snakecpp/io/config/config.hpp"
#include "snakecpp/planar/modes.hpp"
#include "snakecpp/spatial/modes.hpp"

namespace snakecpp {

/// The planar target of [target], starting at the regulated variables w0 of the initial state.
inline PiecewiseLinearTarget planar_target(const config::Target& t, const Vector6<double>& w0) {
  std::vector<double> times;
  std::vector<Vector6<double>> points;
  if (t.type == "linear") {
    times.push_back(t.t_end);
    points.push_back(Eigen::Map<const Vector6<double>>(t.w_e.data()));
  } else {
    times = t.times;
    for (const auto& p : t.points) points.push_back(Eigen::Map<const Vector6<double>>(p.data()));
  }
  if (t.relative)
    for (auto& p : points) p += w0;
  return PiecewiseLinearTarget(w0, times, points);
}

/// The 3D target of [target] from the initial w_bar_0. "handcart": to the grip pose (the handle height with level
/// links, roll = pitch = 0 at both ends) by grip_time, then `distance` straight ahead in x by t_end.
inline spatial::SpatialTarget spatial_target(const config::Target& t, const Vector12<double>& w0) {
  if (t.type == "handcart") {
    Vector12<double> grip = w0;
    const double h = t.handle_height > 0 ? t.handle_height : w0(2);
    for (int o : {0, 6}) {
      grip(o + 2) = h;
      grip(o + 3) = 0;
      grip(o + 4) = 0;
    }
    Vector12<double> end = grip;
    end(0) += t.distance;
    end(6) += t.distance;
    return spatial::SpatialTarget(w0, {t.grip_time, t.t_end}, {grip, end});
  }
  std::vector<Vector12<double>> pts;
  for (const auto& p : t.points) {
    Vector12<double> w;
    for (int a = 0; a < 12; ++a) w(a) = p[a] + (t.relative ? w0(a) : 0.0);
    pts.push_back(w);
  }
  return spatial::SpatialTarget(w0, t.times, pts);
}

/// The loop's timing of [control].
inline LoopSettings loop_settings(const config::Config& cfg) { return cfg.control; }

/// The planar loop of `cfg`. \throws config::ConfigError when the candidates or the model are out of range.
inline LoopSpec<PlanarModeld> planar_loop_spec(const config::Config& cfg) {
  if (cfg.is_spatial()) config::TableReader::fail("this config has a [spatial] section: it is of the 3D model");
  const PlanarModeld model(cfg.robot.n, cfg.robot.link_length);
  const int wheel = cfg.wheel();
  const auto& m = cfg.modes.rules;
  std::vector<Grounded> modes;
  try {
    modes = candidate_modes(cfg.robot.n, wheel, m);
  } catch (const std::invalid_argument& e) {
    config::TableReader::fail(std::string("[modes]: ") + e.what());
  }
  RobotState initial{Eigen::Map<const Vector3<double>>(cfg.initial.head.data()),
                     Eigen::Map<const Eigen::VectorXd>(cfg.initial.phi.data(), cfg.robot.n)};
  Vector6<double> w0;
  w0.head<3>() = initial.head;
  w0.tail<3>() = model.point_pose(initial.head, initial.phi, wheel);
  return LoopSpec<PlanarModeld>{model,
                                wheel,
                                cfg.control.gains,
                                std::move(modes),
                                planar_target(cfg.target, wrapped_w(w0)),
                                initial,
                                loop_settings(cfg),
                                cfg.prediction(),
                                cfg.support()};
}

/// The 3D model of `cfg`.
inline spatial::SpatialModeld spatial_model(const config::Config& cfg) {
  if (!cfg.is_spatial()) config::TableReader::fail("this config has no [spatial] section: it is of the planar model");
  return spatial::SpatialModeld(cfg.robot.n, cfg.robot.link_length, cfg.spatial->n_h, cfg.spatial->n_t);
}

/// The 3D initial state: [initial] phi and [spatial] pitch, with the middle flat at [spatial] middle.
inline spatial::SpatialState spatial_initial_state(const config::Config& cfg, const spatial::SpatialModeld& m) {
  spatial::JointVector<double> q(m.n_j());
  for (int i = 0; i < m.n(); ++i) q(i) = cfg.initial.phi[i];
  for (int i = 0; i < m.n_h() + m.n_t(); ++i) q(m.n() + i) = cfg.spatial->pitch[i];
  const auto& mid = cfg.spatial->middle;
  return {m.place(Vector3<double>(mid[0], mid[1], mid[2]), q), q};
}

/// The 3D loop of `cfg`. \throws config::ConfigError when the candidates are out of range.
inline LoopSpec<spatial::SpatialModeld> spatial_loop_spec(const config::Config& cfg) {
  const spatial::SpatialModeld model = spatial_model(cfg);
  std::vector<Grounded> modes;
  try {
    modes = spatial::spatial_candidate_modes(model, cfg.modes.spatial);
  } catch (const std::invalid_argument& e) {
    config::TableReader::fail(std::string("[modes]: ") + e.what());
  }
  const spatial::SpatialState initial = spatial_initial_state(cfg, model);
  const Vector12<double> w0 = model.regulated(initial.head, initial.phi_bar);
  return LoopSpec<spatial::SpatialModeld>{model,
                                          model.n() - 1,
                                          cfg.control.spatial_gains,
                                          std::move(modes),
                                          spatial_target(cfg.target, w0),
                                          initial,
                                          loop_settings(cfg),
                                          cfg.prediction(),
                                          cfg.support()};
}

/// The kinematic engine's imperfections from [mocap] and [engine]; refuses what it cannot apply.
/// \throws config::ConfigError naming the key.
inline KinematicEngineOptions kinematic_engine_options(const config::Config& cfg) {
  if (cfg.engine.friction_scale != 1.0)
    config::TableReader::fail("[engine] friction_scale: the kinematic engine has no friction to scale (MuJoCo only)");
  if (cfg.engine.mass_scale != 1.0)
    config::TableReader::fail("[engine] mass_scale: the kinematic engine has no mass to scale (MuJoCo only)");
  if (cfg.mocap.latency > cfg.control.dt)
    config::TableReader::fail("[mocap] latency = " + config::TableReader::fmt(cfg.mocap.latency) +
                              " is out of range for the kinematic engine: need <= [control] dt = " +
                              config::TableReader::fmt(cfg.control.dt));
  KinematicEngineOptions o;
  o.substeps = cfg.sim.substeps;
  o.noise_position = cfg.mocap.position_noise("kinematic");
  o.noise_angle = cfg.mocap.angle_noise("kinematic");
  o.latency = cfg.mocap.latency;
  o.seed = static_cast<unsigned long>(cfg.mocap.seed);
  o.link_length_error = cfg.engine.link_length_error;
  return o;
}

}  // namespace snakecpp
