#pragma once
/// \file control/engine.hpp
/// What the loop drives: an engine measures the robot as a robot is measured, and applies the input for one control
/// period. The kinematic engine (control/kinematic_engine.hpp) is C++; the MuJoCo engines are Python subclasses of
/// this class (through a pybind11 trampoline), driven by the same C++ loop and runner (control/experiment.hpp).
///
/// Tutorial
/// --------
///     class MyEngine : public snakecpp::Engine<snakecpp::PlanarModeld> {
///      public:
///       void measure(Head& head, Joints& q) override { head = mocap(); q = encoders(); }
///       double apply(const Joints& u, const Grounded& grounded, double dt) override {
///         lift(grounded); send(u); wait(dt); return largest_side_slip();
///       }
///       std::vector<std::string> extra_columns() const override { return {"x_obj", "y_obj"}; }
///       void extras(double* out) override { out[0] = ...; out[1] = ...; }   // after apply()
///     };
///
/// What an engine must not do: hand the controller the true state where a robot would have a measurement. The
/// head pose comes from the (simulated) motion capture, with its noise and latency; the joint angles from the
/// encoders. Extra columns may log the truth beside it (x_true, ...).
#include <string>
#include <vector>

#include "snakecpp/control/model_traits.hpp"

namespace snakecpp {

template <class Model>
class Engine {
 public:
  using Traits = ModelTraits<Model>;
  using Head = typename Traits::Head;
  using Joints = typename Traits::Joints;
  using Point = typename Traits::Point;

  virtual ~Engine() = default;

  /// The measured head pose (motion capture) and joint angles (encoders) now.
  virtual void measure(Head& head, Joints& q) = 0;

  /// Whether the engine measures the second control point too (then `measure_point` gives it, and the loop takes
  /// the controller's error against it).
  virtual bool measures_point() const { return false; }
  /// The measured pose of the second control point (only called when `measures_point()`).
  virtual void measure_point(Point& /*p*/) {}

  /// Applies the joint input u with the lift pattern of mode `grounded` for dt seconds. Returns the largest side
  /// slip of a grounded wheel over the period [m/s] (the log's `slip`).
  virtual double apply(const Joints& u, const Grounded& grounded, double dt) = 0;

  /// Names of the engine's extra log columns.
  virtual std::vector<std::string> extra_columns() const { return {}; }
  /// Their values after the last apply(), one per name, into `out`.
  virtual void extras(double* /*out*/) {}
};

}  // namespace snakecpp
