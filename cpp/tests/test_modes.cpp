// Mode candidates of conditions (i), (ii') and (iii).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "snakecpp/control/best_candidate.hpp"
#include "snakecpp/planar/modes.hpp"

using namespace snakecpp;

namespace {
// Brute force over all masks, written independently of candidate_modes: count runs with a string.
int count_by_strings(int n, int wheel, int n_g, int n_l, int n_c) {
  int count = 0;
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (mask >> i) & 1 ? 'G' : 'L';
    const int grounded = static_cast<int>(std::count(s.begin(), s.end(), 'G'));
    if (s[wheel] != 'L' || grounded < n_g || grounded > n - n_l) continue;
    if (s.find(std::string(n_c + 1, 'L')) != std::string::npos) continue;
    ++count;
  }
  return count;
}
}  // namespace

TEST(Modes, PaperSettingLiteralReadingGives80) {
  const auto modes = candidate_modes(9, 8, ModeRules{4, 4, 2});
  EXPECT_EQ(modes.size(), 80u);  // the paper says 66: see the README, "Mode candidates"
  for (const auto& g : modes) {
    EXPECT_FALSE(g.test(8));
    EXPECT_GE(g.count(), 4u);
    EXPECT_LE(g.count(), 5u);
    EXPECT_LE(longest_lifted_run(g, 9), 2);
  }
}

TEST(Modes, HeadLinkReadingGivesThePapers66) {
  const auto modes = candidate_modes(9, 8, ModeRules{4, 4, 2, true});
  EXPECT_EQ(modes.size(), 66u);
  // It removes exactly the literal candidates that lift wheels 0 and 1 together.
  int removed = 0;
  for (const auto& g : candidate_modes(9, 8, ModeRules{4, 4, 2})) removed += !g.test(0) && !g.test(1);
  EXPECT_EQ(80 - removed, 66);
}

TEST(Modes, AgreesWithAnIndependentCount) {
  for (int n : {5, 7, 9, 11})
    for (int wheel : {0, n / 2, n - 1})
      for (int n_c : {1, 2, 3})
        EXPECT_EQ(static_cast<int>(candidate_modes(n, wheel, ModeRules{3, 3, n_c}).size()),
                  count_by_strings(n, wheel, 3, 3, n_c))
            << n << " " << wheel << " " << n_c;
}

TEST(Modes, RejectsParametersOutOfRange) {
  EXPECT_THROW(candidate_modes(3, 2, ModeRules{}), std::invalid_argument);
  EXPECT_THROW(candidate_modes(9, 9, ModeRules{}), std::invalid_argument);
  EXPECT_THROW(candidate_modes(9, 8, ModeRules{2, 4, 2}), std::invalid_argument);
  EXPECT_THROW(candidate_modes(9, 8, ModeRules{4, 4, 0}), std::invalid_argument);
  EXPECT_TRUE(candidate_modes(6, 5, ModeRules{4, 4, 2}).empty());  // n_g > n - n_l: no mode
}

TEST(Modes, BestCandidateTakesTheLargestScoreFirstOnTiesAndNeverNaN) {
  const auto modes = candidate_modes(9, 8, ModeRules{4, 4, 2});
  // Score = the mask value: the largest mask wins.
  const auto [i, v] = best_candidate(modes, [](const Grounded& g) { return static_cast<double>(g.to_ulong()); });
  EXPECT_EQ(modes[i], modes.back());
  EXPECT_EQ(v, static_cast<double>(modes.back().to_ulong()));
  // Equal scores: the first candidate.
  EXPECT_EQ(best_candidate(modes, [](const Grounded&) { return 1.0; }).first, 0);
  // NaN never wins over a number, wherever it stands; all NaN gives (0, -inf).
  const Grounded third = modes[2];
  const auto nan_but_third = best_candidate(modes, [&](const Grounded& g) {
    return g == third ? -5.0 : std::numeric_limits<double>::quiet_NaN();
  });
  EXPECT_EQ(nan_but_third.first, 2);
  EXPECT_EQ(nan_but_third.second, -5.0);
  const auto all_nan = best_candidate(modes, [](const Grounded&) { return std::nan(""); });
  EXPECT_EQ(all_nan.first, 0);
  EXPECT_TRUE(std::isinf(all_nan.second) && all_nan.second < 0);
  EXPECT_THROW(best_candidate(std::vector<Grounded>{}, [](const Grounded&) { return 0.0; }), std::invalid_argument);
}
