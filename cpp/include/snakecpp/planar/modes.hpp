#pragma once
/// \file planar/modes.hpp
/// Mode candidates (Section IV-C): which allocations of grounded / lifted wheels the controller may choose.
///
/// Tutorial
/// --------
///     // The paper's setting: n = 9, second control point on the tail wheel, n_g = n_l = 4, n_c = 2.
///     auto modes = snakecpp::candidate_modes(9, 8, {4, 4, 2});   // std::vector<Grounded>, 80 modes
///
/// The conditions, read literally (0-based wheel indices):
///  (i)   the wheel of the second control point is lifted;
///  (ii') n_g <= n_sigma <= n - n_l, with n_sigma the number of grounded wheels;
///  (iii) no run of adjacent lifted wheels is longer than n_c.
///
/// \warning The paper states 66 candidates for n = 9, n_g = n_l = 4, n_c = 2; the literal reading gives 80.
/// One reading gives exactly 66: the head link carries no wheel, so a lifted run that starts at wheel 0 also
/// leaves the head link unsupported and counts one longer in (iii) (`ModeRules::head_link_in_run`). The README
/// ("Mode candidates") records the readings tried and what each gives.
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// The parameters of conditions (ii') and (iii).
struct ModeRules {
  int n_g = 4;  ///< fewest grounded wheels, n_g >= 3 (condition ii')
  int n_l = 4;  ///< fewest lifted wheels, n_l >= 3 (condition ii')
  int n_c = 2;  ///< longest run of adjacent lifted wheels, n_c >= 1 (condition iii)
  bool head_link_in_run = false;  ///< count the wheel-less head link in a lifted run at the head end (66 reading)
};

/// Longest run of adjacent lifted wheels among wheels 0..n-1; with `head_link_in_run`, a run that starts at
/// wheel 0 counts the head link in front of it as one more unsupported unit.
inline int longest_lifted_run(const Grounded& grounded, int n, bool head_link_in_run = false) {
  int best = 0, run = head_link_in_run ? 1 : 0;
  for (int i = 0; i < n; ++i) {
    run = grounded.test(i) ? 0 : run + 1;
    if (run > best) best = run;
  }
  return best;
}

/// Whether `grounded` satisfies conditions (i), (ii') and (iii).
inline bool is_candidate(const Grounded& grounded, int n, int wheel, const ModeRules& rules) {
  const int n_sigma = static_cast<int>(grounded.count());
  return !grounded.test(wheel) && n_sigma >= rules.n_g && n_sigma <= n - rules.n_l &&
         longest_lifted_run(grounded, n, rules.head_link_in_run) <= rules.n_c;
}

/// Every mode that satisfies (i), (ii') and (iii), in increasing order of the bit mask.
/// \throws std::invalid_argument naming the parameter that is out of range.
inline std::vector<Grounded> candidate_modes(int n, int wheel, const ModeRules& rules) {
  if (n < 4 || n > kMaxWheels)
    throw std::invalid_argument("n = " + std::to_string(n) + " is out of range: need 4 <= n <= " +
                                std::to_string(kMaxWheels));
  if (wheel < 0 || wheel >= n)
    throw std::invalid_argument("wheel = " + std::to_string(wheel) + " is out of range: need 0 <= wheel <= " +
                                std::to_string(n - 1));
  if (rules.n_g < 3 || rules.n_g > n)
    throw std::invalid_argument("n_g = " + std::to_string(rules.n_g) + " is out of range: need 3 <= n_g <= n");
  if (rules.n_l < 3 || rules.n_l > n)
    throw std::invalid_argument("n_l = " + std::to_string(rules.n_l) + " is out of range: need 3 <= n_l <= n");
  if (rules.n_c < 1 || rules.n_c > n)
    throw std::invalid_argument("n_c = " + std::to_string(rules.n_c) + " is out of range: need 1 <= n_c <= n");
  if (n > 24) throw std::invalid_argument("candidate_modes enumerates 2^n masks: need n <= 24");
  std::vector<Grounded> out;
  for (unsigned long mask = 0; mask < (1ul << n); ++mask) {
    const Grounded g(mask);
    if (is_candidate(g, n, wheel, rules)) out.push_back(g);
  }
  return out;
}

}  // namespace snakecpp
