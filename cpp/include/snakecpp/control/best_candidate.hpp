#pragma once
/// \file control/best_candidate.hpp
/// Eq. (18) over a finite candidate set: the mode of largest score, whatever the score is (V_m now, the predicted J
/// of eq. 19, the 3D model's V_m).
///
/// Tutorial
/// --------
///     auto [index, J] = snakecpp::best_candidate(modes, [&](const Grounded& g) { return ctrl.mode_cost(h, q, g); });
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// The candidate of largest `score(modes[c])` and that score: eq. (18) over a finite candidate set, whatever J
/// is (V_m now, the predicted J of eq. 19, the 3D model's V_m). Ties go to the first candidate; a NaN score never
/// wins, so if every score is NaN the result is (0, -inf).
/// \throws std::invalid_argument on an empty candidate set.
template <typename Score>
std::pair<int, double> best_candidate(const std::vector<Grounded>& modes, Score&& score) {
  if (modes.empty()) throw std::invalid_argument("modes: the candidate set is empty");
  int best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < modes.size(); ++c) {
    const double v = score(modes[c]);
    if (v > best_score) {
      best_score = v;
      best = static_cast<int>(c);
    }
  }
  return {best, best_score};
}

}  // namespace snakecpp
