#pragma once
/// \file control/settings.hpp
/// The constants of the control loop: the controller of eqs. (9)-(20) for the planar model and the 3D model of the
/// appendix, the mode selection of eq. (19), the loop's timing and the mode filter. Each default is written here and
/// nowhere else: the config reader, the Python bindings and the docs (docs/configuration.md) take them from these
/// structs.
///
/// Tutorial
/// --------
///     snakecpp::ControllerGains g;               // the paper's gains of Section V
///     g.kv = 0.5;  g.validate();                 // std::invalid_argument names the first gain out of range
///     snakecpp::spatial::SpatialGains s;         // the 3D defaults: K_p = 4 I_12, k_u = (0.6, 0, 0)
///
/// Why the 3D defaults differ: V_{u,2} = det(A_bar^T A_bar) of a 12-column A_bar is tiny and stiff, so the 3D model
/// spends its redundancy on the joint limits only (k_{u,2} = 0); docs/spatial_model.md measures it.
#include <cmath>
#include <stdexcept>
#include <string>

#include <limits>

#include "snakecpp/control/input.hpp"
#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/types.hpp"
#include "snakecpp/planar/lift_shape.hpp"
#include "snakecpp/planar/support_margin.hpp"

namespace snakecpp {


/// How the redundant input of eq. (9) is resolved.
enum class Redundancy {
  gradient = 0,  ///< the paper: (I - Bt^+ Bt) k_v eta
  clamped,       ///< the paper's input, projected by a QP onto the joint-velocity bounds that keep |phi| < phi_lim
};

/// Name of a redundancy resolution, as in the config ("gradient", "clamped").
inline const char* to_string(Redundancy r) { return r == Redundancy::clamped ? "clamped" : "gradient"; }

namespace detail {
inline void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
template <typename Vec>
void require_each(const Vec& v, const char* name, bool positive) {
  for (int i = 0; i < v.size(); ++i)
    require(std::isfinite(v(i)) && (positive ? v(i) > 0 : v(i) >= 0),
            std::string(name) + "[" + std::to_string(i) + "] must be finite and " + (positive ? "> 0" : ">= 0"));
}
/// The checks both models share: k_v, k_u, k_m, c_phi, u_lim.
template <typename Gains>
void validate_common(const Gains& g) {
  require_each(g.Kp, "Kp", true);
  require(std::isfinite(g.kv) && g.kv >= 0, "kv must be finite and >= 0");
  require_each(g.ku, "ku", false);
  require_each(g.km, "km", false);
  require(std::isfinite(g.c_phi) && g.c_phi >= 0, "c_phi must be finite and >= 0");
  require(std::isfinite(g.u_lim) && g.u_lim >= 0, "u_lim must be finite and >= 0");
  require(g.rank_tolerance > 0 && g.rank_tolerance < 1, "rank_tolerance must be in (0, 1)");
  require(std::isfinite(g.catch_up) && g.catch_up >= 0, "catch_up must be finite and >= 0");
  require(std::isfinite(g.max_rate) && g.max_rate >= 1 && g.max_rate <= 10, "max_rate must be in [1, 10]");
}
}  // namespace detail

/// Gains and constants of eqs. (9)-(20) of the planar model; the defaults are the paper's (Section V).
struct ControllerGains {
  Vector6<double> Kp = Vector6<double>::Constant(4.0);  ///< diagonal of K_p [1/s]
  double kv = 2.0;                                      ///< k_v
  Vector3<double> ku{0.6, 0.8, 0.0};                    ///< k_{u,1}, k_{u,2}, k_{u,3} of eq. (12)
  Vector2<double> km{0.0, 1.0};                         ///< k_{m,1}, k_{m,2} of eq. (17)
  double c_phi = kPi<double> / 4;                       ///< c_phi of eq. (13) [rad]
  double u_lim = 4.0;                                   ///< u_lim of eq. (20) [rad/s]; 0 disables it
  InputConstraint constraint = InputConstraint::stop;  ///< eq. (20) past u_lim: the paper's stop, or scale (ours)
  double catch_up = 1.0;   ///< scale: the reference catches up its lag at rate 1 + catch_up * lag [1/s]
  double max_rate = 1.5;   ///< scale: the fastest the reference runs while catching up (1 = never faster)
  double rank_tolerance = 1e-10;                        ///< singular values below this times the largest count as 0
  Redundancy redundancy = Redundancy::gradient;         ///< resolution of the redundant input
  bool scale_redundant = false;                         ///< scale k_v N eta into the headroom left under u_lim
  double joint_limit = kPi<double> / 2;                 ///< phi_lim [rad] (clamped)
  double limit_margin = 0.05;                           ///< clamped: the joints stay within phi_lim - margin [rad]
  double limit_gain = 5.0;  ///< clamped: k_lim [1/s], |phi| approaches phi_lim - margin at most at this rate (k_lim dt <= 1)

  /// Throws std::invalid_argument naming the first gain out of range.
  void validate() const {
    detail::validate_common(*this);
    detail::require(joint_limit > 0 && joint_limit <= kPi<double>, "joint_limit must be in (0, pi]");
    detail::require(limit_margin >= 0 && limit_margin < joint_limit, "limit_margin must be in [0, joint_limit)");
    detail::require(std::isfinite(limit_gain) && limit_gain > 0, "limit_gain must be finite and > 0");
  }
};

namespace spatial {

/// Gains and constants of eqs. (9)-(20) for the 3D model (twelve regulated variables).
struct SpatialGains {
  Vector12<double> Kp = Vector12<double>::Constant(4.0);  ///< diagonal of K_p (12 values) [1/s]
  double kv = 2.0;                                       ///< k_v
  Vector3<double> ku{0.6, 0.0, 0.0};                     ///< k_{u,1}, k_{u,2}, k_{u,3} of eq. (12) (see the file comment)
  Vector2<double> km{0.0, 1.0};                          ///< k_{m,1}, k_{m,2} of eq. (17)
  double c_phi = kPi<double> / 4;                        ///< c_phi of eq. (13) [rad], for every joint of phi_bar
  double u_lim = 4.0;                                    ///< u_lim of eq. (20) [rad/s]; 0 disables it
  InputConstraint constraint = InputConstraint::stop;  ///< eq. (20) past u_lim: the paper's stop, or scale (ours)
  double catch_up = 1.0;   ///< scale: the reference catches up its lag at rate 1 + catch_up * lag [1/s]
  double max_rate = 1.5;   ///< scale: the fastest the reference runs while catching up (1 = never faster)
  double rank_tolerance = 1e-10;                         ///< singular values below this times the largest count as 0
  double fd_step = 1e-6;                                 ///< step of the central differences of dA_bar, dB_bar [rad]

  /// Throws std::invalid_argument naming the first gain out of range.
  void validate() const {
    detail::validate_common(*this);
    detail::require(fd_step > 0 && fd_step <= 1e-3, "fd_step must be in (0, 1e-3]");
  }
};

}  // namespace spatial

/// Settings of the predictive selection (control/mode_selection.hpp); the defaults are the paper's (no horizon, no
/// extra terms).
struct PredictionSettings {
  int steps = 0;               ///< horizon in control periods (t_p - t_k = steps * dt); 0 = the paper's t_p = t_k
  double dt = 0.05;            ///< control period [s]
  int substeps = 1;            ///< RK4 substeps per period inside the prediction
  double joint_weight = 0.0;   ///< weight of the worst predicted joint excursion beyond c_phi
  double stop_weight = 0.0;    ///< weight of the fraction of predicted stopped (or, clamped, limited) steps
  double centre_weight = 0.0;  ///< weight of sum_k phi_k^2 at the end of the horizon (joint centring)
  double error_weight = 0.0;   ///< weight of the largest predicted position error [m] over the horizon
  double speed_weight = 0.0;   ///< weight of the mean predicted joint speed beyond speed_free [s/rad]
  double speed_free = 0.5;     ///< joint speed [rad/s] up to which the speed term costs nothing
  double vm_floor = 0.0;       ///< V_m of eq. (17) below which a predicted step counts against its mode
  double vm_weight = 0.0;      ///< weight of the fraction of predicted steps with V_m < vm_floor
  double switch_weight = 0.0;  ///< weight of the fraction of wheels that a switch to the mode lifts or lowers
};

/// Largest number of predicted steps per candidate (a config's horizon / dt is checked against it): 10^4 steps
/// at n = 9 and 80 candidates is about a second of computation.
inline constexpr int kMaxPredictionSteps = 10000;

/// Where the mode selection runs (control/loop.hpp, control/selection_thread.hpp).
enum class SelectionTiming {
  in_cycle = 0,  ///< in the step at t_k, on the state at t_k, applied at once (the paper; `snakecpp simulate`)
  thread,        ///< in a thread of its own, on the state at t_k, applied at t_k + t_sigma (`snake-controller`)
};

/// Name of a selection timing, as in the config ("in_cycle", "thread").
inline const char* to_string(SelectionTiming s) { return s == SelectionTiming::thread ? "thread" : "in_cycle"; }

/// Timing of the loop and its rule on a stop (control/loop.hpp).
struct LoopSettings {
  double dt = 0.05;               ///< control period [s]
  double t_sigma = 2.0;           ///< mode switching period [s], >= dt
  bool reselect_on_stop = false;  ///< on a stop by eq. (20), select at once among the modes it does not stop (ours)
  SelectionTiming selection = SelectionTiming::in_cycle;  ///< where the selection runs, and when it applies
};

/// [modes] min_support_margin and min_lift_clearance, their options, the [robot] mass model and the lift shape the
/// modes are commanded with (control/mode_filter.hpp).
struct SupportCondition {
  double min_margin = std::numeric_limits<double>::quiet_NaN();  ///< [m]; NaN: off
  bool predict = false;          ///< also along the predicted hold (t_sigma)
  int predict_every = 10;        ///< predicted steps between two checks (and the last), of either condition
  double fallback_band = 0.005;  ///< [m] when none passes: the candidates within this of the best margin
  MassModel mass;                ///< [robot] link_mass, wheel_mass, wheel_track
  /// Smallest rest clearance of the lifted tyres (planar/lift_clearance.hpp), as a fraction of lift.lift_height;
  /// NaN: off.
  double min_lift_clearance = std::numeric_limits<double>::quiet_NaN();
  bool lift_predict = false;            ///< the rest clearance also along the predicted hold (t_sigma)
  double lift_fallback_band = 0.1;      ///< fraction of the lift: when none passes, those within this of the best
  LiftShapeSettings lift;               ///< the lift shape the modes are commanded with (its track: mass.wheel_track)

  /// Whether the support-margin condition is on.
  bool margin_enabled() const { return std::isfinite(min_margin); }
  /// Whether the rest-clearance condition is on.
  bool lift_enabled() const { return std::isfinite(min_lift_clearance); }
  /// Whether any condition is on.
  bool enabled() const { return margin_enabled() || lift_enabled(); }
};

}  // namespace snakecpp
