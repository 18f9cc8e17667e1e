#pragma once
/// \file control/kinematic_engine.hpp
/// The embedded default engine: the kinematic simulator of the model (RK4 of eq. 4 or eq. 22) with an optional
/// imperfect motion capture and an optional model error, for either model.
///
/// Tutorial
/// --------
///     snakecpp::KinematicEngine<snakecpp::PlanarModeld> engine(loop.model(), loop.initial_state(), opts);
///     engine.measure(head, phi);                          // what the controller sees
///     double slip = engine.apply(u, grounded, 0.05);      // the robot moves for dt
///
/// With the default options the engine is ideal: the measured state is the simulated one. The options are what a
/// real robot has and the model does not (KinematicEngineOptions): Gaussian noise on the measured head pose, seeded;
/// a motion-capture latency (the pose of `latency` seconds ago, interpolated linearly between the ends of the
/// control periods); and a true link length that differs from the controller's by `link_length_error`. The joints
/// are measured exactly (the encoders of the kinematic robot are ideal).
///
/// The planar engine's extra columns are the centre of mass of the links at the measured state of the row
/// (`x_com`, `y_com`); the 3D engine has none, and keeps the projection drift of its simulator (`max_drift()`).
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/control/engine.hpp"

namespace snakecpp {

/// The imperfections of the kinematic robot ([mocap] noise_position, noise_yaw, latency, seed and
/// [engine] link_length_error of the config). The defaults are an ideal robot.
struct KinematicEngineOptions {
  int substeps = 4;               ///< RK4 substeps per control period ([sim] substeps)
  double noise_position = 0.0;    ///< 1 sigma on each measured head position coordinate [m]
  double noise_angle = 0.0;       ///< 1 sigma on each measured head angle [rad]
  double latency = 0.0;           ///< age of the measured head pose [s], 0 <= latency <= dt
  unsigned long seed = 0;         ///< noise seed
  double link_length_error = 0.0; ///< the robot's true l minus the controller's [m]
};

template <class Model>
class KinematicEngine : public Engine<Model> {
 public:
  using Traits = ModelTraits<Model>;
  using Head = typename Traits::Head;
  using Joints = typename Traits::Joints;
  using State = typename Traits::State;

  /// The robot of the controller's `model` (with the true link length of `options`), at `initial`.
  KinematicEngine(const Model& model, const State& initial, const KinematicEngineOptions& options, double dt)
      : controller_model_(model),
        sim_(true_model(model, options), options.substeps),
        state_(initial),
        previous_head_(initial.head),
        options_(options),
        dt_(dt),
        rng_(options.seed) {
    if (!(options.noise_position >= 0) || !(options.noise_angle >= 0))
      throw std::invalid_argument("mocap noise must be >= 0");
    if (!(options.latency >= 0) || !(options.latency <= dt))
      throw std::invalid_argument("mocap latency = " + std::to_string(options.latency) +
                                  " is out of range: need 0 <= latency <= dt = " + std::to_string(dt));
  }

  /// The simulated (true) state.
  const State& state() const { return state_; }
  /// The simulator.
  const typename Traits::Simulator& simulator() const { return sim_; }

  void measure(Head& head, Joints& q) override {
    // The pose `latency` ago lies between the start and the end of the last period (linear in between; angles
    // along the shorter way).
    const double a = options_.latency / dt_;
    head = state_.head;
    if (a > 0) {
      for (int i = 0; i < head.size(); ++i) {
        const double d = is_angle(i) ? wrap_angle(state_.head(i) - previous_head_(i)) : state_.head(i) - previous_head_(i);
        head(i) = state_.head(i) - a * d;
      }
    }
    for (int i = 0; i < head.size(); ++i) {
      const double sd = is_angle(i) ? options_.noise_angle : options_.noise_position;
      if (sd > 0) head(i) += sd * normal_(rng_);
    }
    q = Traits::joints(state_);
    measured_head_ = head;
    measured_q_ = q;
  }

  double apply(const Joints& u, const Grounded& grounded, double dt) override {
    previous_head_ = state_.head;
    return sim_.step(state_, u, grounded, dt);
  }

  std::vector<std::string> extra_columns() const override {
    if constexpr (std::is_same_v<Model, PlanarModeld>) return {"x_com", "y_com"};
    return {};
  }

  void extras(double* out) override {
    if constexpr (std::is_same_v<Model, PlanarModeld>) {
      // The centre of mass at the measured state of this row (before the period's motion).
      const Vector2<double> com = controller_model_.centre_of_mass(measured_head_, measured_q_);
      out[0] = com(0);
      out[1] = com(1);
    }
  }

 private:
  static Model true_model(const Model& m, const KinematicEngineOptions& o) {
    const double l = m.link_length() + o.link_length_error;
    if (!(l > 0)) throw std::invalid_argument("[engine] link_length_error leaves no link: need l + error > 0");
    if constexpr (std::is_same_v<Model, PlanarModeld>) return PlanarModeld(m.n(), l);
    else return Model(m.n(), l, m.n_h(), m.n_t());
  }
  /// Whether entry i of the head pose is an angle (planar: theta; 3D: roll, pitch, yaw).
  static bool is_angle(int i) { return Traits::kW == 6 ? i == 2 : i >= 3; }

  Model controller_model_;
  typename Traits::Simulator sim_;
  State state_;
  Head previous_head_;
  Head measured_head_ = Head::Zero();
  Joints measured_q_;
  KinematicEngineOptions options_;
  double dt_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

}  // namespace snakecpp
