#pragma once
/// \file math/held_input_rk4.hpp
/// One classical RK4 step of the head pose under a joint input held over the step (zero-order hold).
///
/// Tutorial
/// --------
///     // rate(head, joints, &slip) -> head velocity, from the grounded wheels' constraints
///     double worst_slip = 0;
///     held_input_rk4_step(state.head, state.phi, u, h, joints_tmp, rate, worst_slip);
///
/// With u held, the joints move linearly in time (joints(tau) = joints + tau u), so they need no RK4 stages of
/// their own: only the head pose, whose rate depends on the joints, is integrated, with the joints evaluated at the
/// stage times 0, h/2, h/2, h. The planar simulator (planar/simulator.hpp, head = (x, y, theta)) and the 3D one
/// (spatial/simulator.hpp, head = 6-DOF pose) share this step; each supplies its own rate.
#include <algorithm>

namespace snakecpp {

/// Advances `head` and `joints` by h under the held input u. `rate(head, joints, &slip)` returns the head
/// velocity and writes the constraint residual of that evaluation; `worst_slip` is raised to the largest of the
/// four. `joints_tmp` is caller-owned scratch of the joints' size (so that the step does not allocate).
template <typename Head, typename Joints, typename Rate>
void held_input_rk4_step(Head& head, Joints& joints, const Joints& u, double h, Joints& joints_tmp, Rate&& rate,
                         double& worst_slip) {
  double s = 0;
  const Head k1 = rate(head, joints, &s);
  worst_slip = std::max(worst_slip, s);
  joints_tmp = joints + 0.5 * h * u;
  const Head k2 = rate(Head(head + 0.5 * h * k1), joints_tmp, &s);
  worst_slip = std::max(worst_slip, s);
  const Head k3 = rate(Head(head + 0.5 * h * k2), joints_tmp, &s);
  worst_slip = std::max(worst_slip, s);
  joints_tmp = joints + h * u;
  const Head k4 = rate(Head(head + h * k3), joints_tmp, &s);
  worst_slip = std::max(worst_slip, s);
  head += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  joints = joints_tmp;
}

}  // namespace snakecpp
