#pragma once
/// \file control/set_down.hpp
/// The set-down at a mode switch ([modes] set_down): which wheels are commanded down at time t. For `set_down`
/// seconds after a switch the wheels grounded in the old *or* the new mode are down; then those of the new mode. So
/// the new mode's wheels reach the floor before the wheels it lifts rise, and the body never stands on fewer wheels
/// than either mode gives it. `snake-controller` lifts the wheels of down(t) (firmware/firmware_loop.hpp), the
/// MuJoCo handcart bench too (python/snakecpp/mujoco/handcart/bench.py).
///
/// Tutorial
/// --------
///     snakecpp::SetDown sd(0.1);                    // [modes] set_down [s]
///     sd.reset(first_mode);                         // the wheels stand as first_mode: no set-down under way
///     const snakecpp::Grounded& down = sd.command(t, rec.grounded);   // each step: lift every wheel not in `down`
///     sd.down(t + h);                               // between steps (a physics substep), for the same mode
///
/// The controller's mode is always the new one at once (its model, its input u); only the wheels that mode lifts
/// rise late. Why: a switch on the MuJoCo handcart lifted the old mode's wheels while the new mode's were still in
/// the air, the body dropped onto a lifted wheel and jolted the handle out of a fork (19/30 runs held it over 30
/// seeds, 26/30 with set_down = 0.1; docs/handcart_mujoco.md).
///
/// A switch during a set-down (the mode changes again within `set_down`) starts a new set-down from the wheels
/// down at that moment: the new mode's wheels join them, and nothing rises until `set_down` after the last
/// switch. So a wheel rises only once every wheel of the mode it leaves the body on has been commanded down for
/// `set_down` (taking the last two modes only would lift wheels of the first mode while the second's may still be
/// on their way down). Switches closer than `set_down` keep adding wheels until they stop. They are rare: modes are
/// held for t_sigma (1-2 s in the examples), and only a re-selection on a stop (`[control] reselect_on_stop`)
/// switches sooner.
///
/// A set-down ends at t_switch + set_down up to 1e-9 s of rounding (kSetDownRounding), so that a set-down of
/// 0.1 s at dt = 0.05 s covers exactly the two steps at and after the switch, whatever the sum of times rounds to.
/// set_down = 0 is the switch at once: down(t) is the mode.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// How much earlier than t_switch + set_down a set-down may end, for the rounding of times [s].
inline constexpr double kSetDownRounding = 1e-9;

/// True while a set-down of `set_down` seconds that began at `t_switch` is under way at time `t`.
inline bool setting_down(double t_switch, double set_down, double t) {
  return set_down > 0 && t < t_switch + set_down - kSetDownRounding;
}

/// The wheels commanded down at time `t` (>= t_switch) after a switch at `t_switch` from the wheels `before` (down
/// when the switch came) to the mode `after`: both for `set_down` seconds, then `after`.
inline Grounded commanded_down(const Grounded& before, const Grounded& after, double t_switch, double set_down,
                               double t) {
  return setting_down(t_switch, set_down, t) ? (before | after) : after;
}

/// The set-down of a run: the mode commanded at each step, and the wheels down at any time since (see the file
/// comment). Fixed size, allocation-free.
class SetDown {
 public:
  /// A set-down of `set_down` seconds (0: none). \throws std::invalid_argument outside 0..10 s or non-finite.
  explicit SetDown(double set_down = 0.0) : set_down_(set_down) {
    if (!(set_down >= 0 && set_down <= 10))
      throw std::invalid_argument("SetDown: set_down = " + std::to_string(set_down) + " must be in 0..10 s");
  }

  /// The wheels stand as `mode` (at the start: what homing or the settle brought them to); no set-down under way.
  void reset(const Grounded& mode) {
    mode_ = before_ = down_ = mode;
    t_switch_ = -std::numeric_limits<double>::infinity();
    has_mode_ = true;
  }

  /// The controller runs `mode` from time `t` on; a mode other than the last one starts a set-down at `t` (the
  /// first command after construction only takes the mode). Returns down(t).
  const Grounded& command(double t, const Grounded& mode) {
    if (!has_mode_) {
      reset(mode);
    } else if (mode != mode_) {
      before_ = down(t);  // a switch during a set-down keeps every wheel that is down now
      t_switch_ = t;
      mode_ = mode;
    }
    down_ = down(t);
    return down_;
  }

  /// The wheels commanded down at time `t` (not before the last command): both modes' within a set-down, else
  /// the mode.
  Grounded down(double t) const { return commanded_down(before_, mode_, t_switch_, set_down_, t); }

  /// True while a set-down is under way at time `t`.
  bool setting_down(double t) const { return snakecpp::setting_down(t_switch_, set_down_, t); }

  const Grounded& mode() const { return mode_; }  ///< the mode of the last command
  double t_switch() const { return t_switch_; }   ///< time of the last switch (-inf: none yet) [s]
  double set_down() const { return set_down_; }   ///< the set-down [s]

 private:
  double set_down_;
  Grounded mode_, before_, down_;
  double t_switch_ = -std::numeric_limits<double>::infinity();
  bool has_mode_ = false;
};

}  // namespace snakecpp
