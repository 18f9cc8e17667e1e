#pragma once
/// \file spatial/modes.hpp
/// Mode candidates of the 3D model: which wheels of the grounded middle touch the ground (Section IV-C applied to
/// the middle g0..g1 of spatial/model.hpp).
///
/// Tutorial
/// --------
///     snakecpp::spatial::SpatialModeld model(15, 0.0685, 3, 3);
///     snakecpp::spatial::SpatialModeRules rules;                     // n_g, n_l, n_c, pin_ends
///     auto modes = snakecpp::spatial::spatial_candidate_modes(model, rules);   // std::vector<Grounded>
///
/// The conditions, over the M = g1 - g0 + 1 wheels of the middle (the raised wheels are always lifted):
///  (i)   does not apply: the second control point (the tail) is raised, its wheel is off the ground anyway;
///  (ii') n_g <= n_sigma <= M - n_l, and n_sigma + 9 <= n_j so that B_bar can have full row rank;
///  (iii) no run of adjacent lifted middle wheels is longer than n_c (modes.hpp's longest_lifted_run);
///  pin_ends (ours, on by default): wheels g0 and g1 stay grounded. They carry the raised head and tail
///  (the pitch joints that lift them sit on these wheels); lifting one of them would leave a raised end and the
///  next lifted wheels hanging together, which a real robot's pitch servos are not built to hold.
///
/// \warning The count grows as 2^M; M is limited to 24.
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/planar/modes.hpp"
#include "snakecpp/spatial/model.hpp"

namespace snakecpp::spatial {

/// The parameters of the conditions above.
struct SpatialModeRules {
  int n_g = 4;           ///< fewest grounded middle wheels (>= 3: A' needs n_sigma + 3 >= 6 rows)
  int n_l = 4;           ///< fewest lifted middle wheels (>= 0)
  int n_c = 2;           ///< longest run of adjacent lifted middle wheels (>= 1)
  bool pin_ends = true;  ///< keep wheels g0 and g1 grounded
};

/// Whether `grounded` (absolute wheel bits) is a candidate of `model` under `rules`.
template <typename Scalar>
bool is_spatial_candidate(const Grounded& grounded, const SpatialModel<Scalar>& model, const SpatialModeRules& rules) {
  const int g0 = model.first_ground_wheel(), g1 = model.last_ground_wheel(), M = g1 - g0 + 1;
  for (int i = 0; i < model.n(); ++i)
    if (grounded.test(i) && !model.in_middle(i)) return false;
  if ((grounded >> model.n()).any()) return false;
  const int n_sigma = static_cast<int>(grounded.count());
  if (n_sigma < rules.n_g || n_sigma > M - rules.n_l || n_sigma + 9 > model.n_j()) return false;
  if (rules.pin_ends && (!grounded.test(g0) || !grounded.test(g1))) return false;
  return longest_lifted_run(grounded >> g0, M) <= rules.n_c;
}

/// Every candidate mode of `model`, in increasing order of the bit mask.
/// \throws std::invalid_argument naming the parameter out of range, or if no mode qualifies.
template <typename Scalar>
std::vector<Grounded> spatial_candidate_modes(const SpatialModel<Scalar>& model, const SpatialModeRules& rules) {
  const int g0 = model.first_ground_wheel(), M = model.last_ground_wheel() - g0 + 1;
  if (rules.n_g < 3 || rules.n_g > M)
    throw std::invalid_argument("n_g = " + std::to_string(rules.n_g) + " is out of range: need 3 <= n_g <= " +
                                std::to_string(M) + " (wheels in the grounded middle)");
  if (rules.n_l < 0 || rules.n_l > M - 3)
    throw std::invalid_argument("n_l = " + std::to_string(rules.n_l) + " is out of range: need 0 <= n_l <= " +
                                std::to_string(M - 3));
  if (rules.n_c < 1 || rules.n_c > M)
    throw std::invalid_argument("n_c = " + std::to_string(rules.n_c) + " is out of range: need 1 <= n_c <= " +
                                std::to_string(M));
  if (M > 24) throw std::invalid_argument("the grounded middle has " + std::to_string(M) + " wheels: need <= 24");
  std::vector<Grounded> out;
  for (unsigned long mask = 0; mask < (1ul << M); ++mask) {
    const Grounded g = Grounded(mask) << g0;
    if (is_spatial_candidate(g, model, rules)) out.push_back(g);
  }
  if (out.empty())
    throw std::invalid_argument("no mode satisfies n_g = " + std::to_string(rules.n_g) + ", n_l = " +
                                std::to_string(rules.n_l) + ", n_c = " + std::to_string(rules.n_c) +
                                " and n_sigma + 9 <= n_j = " + std::to_string(model.n_j()));
  return out;
}

}  // namespace snakecpp::spatial
