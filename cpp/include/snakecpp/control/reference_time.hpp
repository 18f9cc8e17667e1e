#pragma once
/// \file control/reference_time.hpp
/// The reference time of the time-scaled target (`[control] constraint = "scale"`): the path parameter t_ref at which
/// the loop reads w_d, and how it advances.
///
/// Tutorial
/// --------
///     snakecpp::ReferenceTime ref;                                  // no lag at t = 0
///     const double rate = ref.rate(gains);                          // >= 1: catching up a lag
///     target.at(ref.t_ref(t), w_d, w_d_dot);
///     auto in = controller.input(head, phi, mode, w_d, rate * w_d_dot);
///     ref.advance(rate * in.scale, dt);                             // in.scale < 1 when u was scaled to u_lim
///
/// Why: under the paper's rule (zero and wait) the target runs on while u = 0, the error grows, and with it |u| past
/// u_lim in every mode, so the robot never moves again (the latch). With `scale`, eq. (20) scales u to u_lim instead
/// (control/input.hpp), and the reference advances at the same fraction of its rate: the error dynamics stay
/// e' = -s K_p e. When the input has room again the reference catches up its lag t - t_ref at
/// rate = min(max_rate, 1 + catch_up (t - t_ref)), so that after a slip burst or a push the robot returns to the
/// target's own timing, not only to its path. With catch_up dt <= 1 the lag never turns negative
/// (and rounding is clipped at 0).
#include <algorithm>

namespace snakecpp {

/// The reference time as its lag behind t: t_ref = t - lag. Kept as the lag, not as a sum of dt, so that while
/// nothing is scaled (rate 1) t_ref is t exactly, bit for bit, and the loop makes the paper's decisions.
struct ReferenceTime {
  double lag = 0;  ///< t - t_ref [s], >= 0

  /// The time at which the target is read at time t.
  double t_ref(double t) const { return t - lag; }

  /// The rate asked of the reference (before the input constraint scales it): 1 without a lag, up to max_rate
  /// while catching up. `Gains` has catch_up [1/s] and max_rate (ControllerGains, SpatialGains).
  template <class Gains>
  double rate(const Gains& g) const {
    return lag > 0 ? std::min(g.max_rate, 1.0 + g.catch_up * lag) : 1.0;
  }

  /// Advances the reference over dt at `rate` (the asked rate times the input's scale).
  void advance(double rate, double dt) { lag = std::max(0.0, lag + (1.0 - rate) * dt); }
};

}  // namespace snakecpp
