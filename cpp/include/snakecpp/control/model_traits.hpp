#pragma once
/// \file control/model_traits.hpp
/// What the control loop needs to know about a kinematic model: its state, controller, simulator, target and the
/// names of its regulated variables. One specialisation per model; the loop, the predictive selection, the
/// kinematic engine and the log are written once over these traits (as manif writes its algorithms once over Lie
/// groups).
///
/// Tutorial
/// --------
///     using T = snakecpp::ModelTraits<snakecpp::PlanarModeld>;
///     T::Controller ctrl = T::make_controller(model, wheel, gains);     // TwoPointController
///     T::State s = T::state(head, phi);                                   // RobotState
///     T::joints(s);                                                       // phi (3D: phi_bar)
///
/// The planar model regulates w = (x_h, y_h, theta_h, x_k, y_k, theta_k) (eq. 7); the 3D model
/// w_bar = (p_bar_h, p_bar_t), each (x, y, z, roll, pitch, yaw) (eq. 24). Both logs name the head `_h`, the second
/// control point `_k`, and the yaw `theta`, so that the same quantity has the same column name in both.
#include <string>
#include <vector>

#include "snakecpp/control/spatial_controller.hpp"
#include "snakecpp/control/target.hpp"
#include "snakecpp/control/two_point_controller.hpp"
#include "snakecpp/planar/simulator.hpp"
#include "snakecpp/spatial/simulator.hpp"

namespace snakecpp {

template <class Model>
struct ModelTraits;

/// The planar model of Section III.
template <>
struct ModelTraits<PlanarModeld> {
  static constexpr int kW = 6;                         ///< regulated variables
  static constexpr const char* kName = "planar";       ///< for messages and summaries
  using Head = Vector3<double>;                        ///< p_h = (x_h, y_h, theta_h)
  using Joints = VectorN<double>;                      ///< phi
  using Point = Vector3<double>;                       ///< pose of the second control point p_k
  using W = Vector6<double>;                           ///< w
  using Gains = ControllerGains;
  using Controller = TwoPointController;
  using Input = ControlInput;
  using Simulator = KinematicSimulator;
  using State = RobotState;
  using Target = PiecewiseLinearTarget;

  static Controller make_controller(const PlanarModeld& m, int wheel, const Gains& g) { return {m, wheel, g}; }
  static State state(const Head& head, const Joints& q) { return {head, q}; }
  static Joints& joints(State& s) { return s.phi; }
  static const Joints& joints(const State& s) { return s.phi; }
  static int joint_count(const PlanarModeld& m) { return m.n(); }
  static int wheel_count(const PlanarModeld& m) { return m.n(); }
  static W wrapped(const W& w) { return wrapped_w(w); }
  /// w with the second control point's pose replaced by a measured one.
  static W with_point(const W& w, const Point& p) {
    W out = w;
    out.tail<3>() = p;
    return out;
  }
  /// |position error| of the head and of the second control point [m].
  static double head_position_error(const W& e) { return e.head<2>().norm(); }
  static double point_position_error(const W& e) { return e.segment<2>(3).norm(); }
  static std::vector<std::string> w_names() { return {"x_h", "y_h", "theta_h", "x_k", "y_k", "theta_k"}; }
};

/// The 3D head-and-tail model of the appendix.
template <>
struct ModelTraits<spatial::SpatialModeld> {
  static constexpr int kW = 12;
  static constexpr const char* kName = "spatial";
  using Head = Vector6<double>;                        ///< p_bar_h = (x, y, z, roll, pitch, yaw)
  using Joints = spatial::JointVector<double>;         ///< phi_bar
  using Point = Vector6<double>;                       ///< p_bar_t, the tail
  using W = Vector12<double>;                          ///< w_bar
  using Gains = spatial::SpatialGains;
  using Controller = spatial::SpatialController;
  using Input = spatial::SpatialControlInput;
  using Simulator = spatial::SpatialSimulator;
  using State = spatial::SpatialState;
  using Target = spatial::SpatialTarget;

  /// The second control point of the 3D model is the tail: `wheel` must be the tail wheel.
  static Controller make_controller(const spatial::SpatialModeld& m, int wheel, const Gains& g) {
    if (wheel != m.n() - 1)
      throw std::invalid_argument("the 3D model's second control point is the tail: wheel must be n - 1 = " +
                                  std::to_string(m.n() - 1));
    return {m, g};
  }
  static State state(const Head& head, const Joints& q) { return {head, q}; }
  static Joints& joints(State& s) { return s.phi_bar; }
  static const Joints& joints(const State& s) { return s.phi_bar; }
  static int joint_count(const spatial::SpatialModeld& m) { return m.n_j(); }
  static int wheel_count(const spatial::SpatialModeld& m) { return m.n(); }
  static W wrapped(const W& w) { return wrapped_w_bar(w); }
  static W with_point(const W& w, const Point& p) {
    W out = w;
    out.tail<6>() = p;
    return out;
  }
  static double head_position_error(const W& e) { return e.head<3>().norm(); }
  static double point_position_error(const W& e) { return e.segment<3>(6).norm(); }
  static std::vector<std::string> w_names() {
    return {"x_h", "y_h", "z_h", "roll_h", "pitch_h", "theta_h", "x_k", "y_k", "z_k", "roll_k", "pitch_k", "theta_k"};
  }
};

}  // namespace snakecpp
