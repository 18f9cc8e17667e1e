#pragma once
/// \file control/input.hpp
/// What one evaluation of the controller gives, for both models, and the input constraint of eq. (20).
///
/// Tutorial
/// --------
///     const snakecpp::ControlInput in = controller.input(head, phi, grounded, w_d, w_d_dot);
///     if (in.stopped) std::puts(snakecpp::to_string(in.status));   // "input_limit", "singular", "non_finite"
///     send(in.u);                                                    // never NaN; zero when stopped
///     loop_time += in.scale * dt;        // constraint = "scale": u was scaled by in.scale, so is the reference
///
/// The planar controller regulates six variables (ControlInput), the 3D one twelve (spatial::SpatialControlInput);
/// everything else is the same, so one template holds both.
#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// Why an input was (or was not) zeroed.
enum class InputStatus {
  ok = 0,          ///< u from eq. (9), within u_lim
  input_limit,     ///< |u| > u_lim: zeroed by eq. (20)
  singular,        ///< Bt lost rank (singular configuration II): zeroed
  non_finite,      ///< a NaN or inf appeared: zeroed
  limited,         ///< clamped: the task needs a joint past its limit; the limits won, tracking is not exact
  scaled,          ///< |u| > u_lim: scaled down to u_lim (constraint = "scale"), the reference slowed with it
};

/// What eq. (20) does with an input past u_lim.
enum class InputConstraint {
  stop = 0,  ///< the paper: u = 0 (the loop waits for the next selection, or reselects)
  scale,     ///< ours: u scaled down to |u| = u_lim, and the reference time by the same factor (control/loop.hpp)
};

/// Name of an input constraint, as in the config ("stop", "scale").
inline const char* to_string(InputConstraint c) { return c == InputConstraint::scale ? "scale" : "stop"; }

/// Short name of a status, for logs.
inline const char* to_string(InputStatus s) {
  switch (s) {
    case InputStatus::ok: return "ok";
    case InputStatus::input_limit: return "input_limit";
    case InputStatus::singular: return "singular";
    case InputStatus::non_finite: return "non_finite";
    case InputStatus::limited: return "limited";
    case InputStatus::scaled: return "scaled";
  }
  return "?";
}

/// The result of one controller evaluation with `Dim` regulated variables (6 planar, 12 in 3D).
template <int Dim>
struct ControlInputT {
  VectorN<double> u;                     ///< joint input to apply (zero when stopped) [rad/s]
  VectorN<double> u_raw;                 ///< eq. (9) (after the redundancy resolution) before the input constraint
  bool stopped = false;                  ///< true when u was zeroed
  InputStatus status = InputStatus::ok;  ///< why
  Eigen::Matrix<double, Dim, 1> error = Eigen::Matrix<double, Dim, 1>::Zero();  ///< w_d - w, angles wrapped
  double V_u = 0;                        ///< subtask cost of eq. (12)
  double V_m = 0;                        ///< mode cost of eq. (17) of the current mode
  double s_min_A = 0;                    ///< smallest singular value of At (planar: NaN unless k_{m,1} > 0)
  double s_min_B = 0;                    ///< smallest singular value of Bt (0 with more rows than joints)
  int active_limits = 0;                 ///< clamped: joint-velocity bounds active in the QP (0 when none binds)
  double scale = 1;                      ///< u = scale * u_raw: < 1 when scaled to u_lim, 0 when stopped
};

/// The planar controller's output (six regulated variables).
using ControlInput = ControlInputT<6>;

/// The closing step of eq. (9) with the input constraint (20), shared by the planar and the 3D controller:
/// sets `out.u`, `out.stopped`, `out.status` and `out.scale` from `out.u_raw` (which must be sized; `out.u` must be
/// zero). In order: a non-finite u_raw gives non_finite (and u_raw is zeroed, so that no NaN leaves the
/// controller), a Bt without full row rank gives singular, |u_raw| > u_lim (u_lim > 0) gives input_limit with
/// u = 0 under `stop`, or scaled with u = (u_lim / |u_raw|) u_raw under `scale`; otherwise u = u_raw, with status
/// `limited` if `limited`.
///
/// Why scaling is consistent: the grounded wheels constrain A p_h' = B phi' (eq. 2), which is linear, so
/// u = s u_raw moves the regulated variables at s times the velocity eq. (9) asked for, w' = s (w_d' + K_p e).
/// Slowing the reference by the same s (w_d' taken at s times its rate) leaves e' = -s K_p e: the error still
/// decays, only more slowly, and the target cannot run away while the input is held at u_lim.
template <int Dim>
void apply_input_constraint(ControlInputT<Dim>& out, bool full_row_rank, double u_lim, bool limited,
                            InputConstraint constraint = InputConstraint::stop) {
  out.scale = 0;
  if (!out.u_raw.allFinite()) {
    out.stopped = true;
    out.status = InputStatus::non_finite;
    out.u_raw.setZero();
  } else if (!full_row_rank) {
    out.stopped = true;
    out.status = InputStatus::singular;
  } else if (u_lim > 0 && out.u_raw.norm() > u_lim) {
    if (constraint == InputConstraint::scale) {
      out.scale = u_lim / out.u_raw.norm();
      out.u = out.scale * out.u_raw;
      out.status = InputStatus::scaled;
    } else {
      out.stopped = true;
      out.status = InputStatus::input_limit;
    }
  } else {
    out.u = out.u_raw;
    out.scale = 1;
    if (limited) out.status = InputStatus::limited;
  }
}

namespace spatial {
/// The 3D controller's output (twelve regulated variables).
using SpatialControlInput = ControlInputT<12>;
}  // namespace spatial

}  // namespace snakecpp
