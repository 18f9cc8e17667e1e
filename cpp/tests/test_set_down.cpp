// SetDown (control/set_down.hpp): the wheels commanded down at a mode switch. Without a switch the mode; for
// set_down after a switch both modes' wheels, then the new mode's; a switch during a set-down keeps every wheel down
// at that moment; set_down = 0 is the switch at once; and nothing allocates.
#include <gtest/gtest.h>

#include <string>

#include "allocation_counter.hpp"
#include "snakecpp/control/set_down.hpp"

using namespace snakecpp;

namespace {

/// A mask from a string of 0/1, head to tail (1 = grounded), as log.csv writes `grounded`.
Grounded mask(const std::string& s) {
  Grounded g;
  for (std::size_t i = 0; i < s.size(); ++i) g.set(i, s[i] == '1');
  return g;
}

const Grounded kA = mask("110110011");
const Grounded kB = mask("011011011");
const Grounded kC = mask("101101101");

}  // namespace

TEST(SetDown, WithoutASwitchTheModeIsDown) {
  SetDown sd(0.1);
  sd.reset(kA);
  for (int k = 0; k < 40; ++k) {
    EXPECT_EQ(sd.command(0.05 * k, kA), kA) << "step " << k;
    EXPECT_FALSE(sd.setting_down(0.05 * k));
  }
  EXPECT_EQ(sd.down(2.5), kA);
}

TEST(SetDown, TheFirstCommandWithoutResetTakesItsMode) {
  SetDown sd(0.1);
  EXPECT_EQ(sd.command(3.0, kB), kB);
  EXPECT_FALSE(sd.setting_down(3.0));
}

TEST(SetDown, AtASwitchBothModesWheelsStayDownForSetDownThenTheNewModes) {
  SetDown sd(0.1);
  sd.reset(kA);
  EXPECT_EQ(sd.command(6 * 0.05, kA), kA);
  // The switch at step 7 of dt = 0.05: A | B for 0.1 s, i.e. steps 7 and 8. Step 9's time 9 * 0.05 = 0.45 is one
  // rounding below 7 * 0.05 + 0.1 = 0.45000000000000007: the set-down must end there all the same.
  const Grounded both = kA | kB;
  ASSERT_NE(both, kA);
  ASSERT_NE(both, kB);
  ASSERT_LT(9 * 0.05, 7 * 0.05 + 0.1);
  EXPECT_EQ(sd.command(7 * 0.05, kB), both);
  EXPECT_TRUE(sd.setting_down(7 * 0.05));
  EXPECT_EQ(sd.mode(), kB);  // the controller's mode is the new one at once
  EXPECT_EQ(sd.down(7 * 0.05 + 0.049), both);  // between steps (a physics substep)
  EXPECT_EQ(sd.command(8 * 0.05, kB), both);
  EXPECT_EQ(sd.command(9 * 0.05, kB), kB);
  EXPECT_FALSE(sd.setting_down(9 * 0.05));
  EXPECT_EQ(sd.down(7 * 0.05 + 0.1 - 2e-9), both);
  EXPECT_EQ(sd.command(10 * 0.05, kB), kB);
}

TEST(SetDown, ASwitchDuringASetDownKeepsEveryWheelDownThatIsDownThenUntilSetDownAfterIt) {
  SetDown sd(0.2);
  sd.reset(kA);
  EXPECT_EQ(sd.command(1.0, kB), kA | kB);
  // C comes 0.1 s later: A | B stays down and C's wheels join it, for 0.2 s from the second switch.
  EXPECT_EQ(sd.command(1.1, kC), kA | kB | kC);
  EXPECT_EQ(sd.down(1.25), kA | kB | kC);  // past the first set-down's end (1.2): nothing rises yet
  EXPECT_EQ(sd.down(1.2999), kA | kB | kC);
  EXPECT_EQ(sd.down(1.3), kC);
  EXPECT_DOUBLE_EQ(sd.t_switch(), 1.1);
  // A switch back to the mode before, within its set-down: a switch like any other.
  EXPECT_EQ(sd.command(1.35, kB), kB | kC);
  EXPECT_EQ(sd.command(1.4, kB), kB | kC);
  EXPECT_EQ(sd.command(1.55, kB), kB);
}

TEST(SetDown, ZeroIsTheSwitchAtOnce) {
  SetDown sd(0.0);
  sd.reset(kA);
  const Grounded modes[] = {kA, kB, kB, kC, kA, kA, kB};
  for (int k = 0; k < 7; ++k) {
    const double t = 0.05 * k;
    EXPECT_EQ(sd.command(t, modes[k]), modes[k]) << "step " << k;
    EXPECT_EQ(sd.down(t), modes[k]);
    EXPECT_FALSE(sd.setting_down(t));
  }
  EXPECT_EQ(commanded_down(kA, kB, 1.0, 0.0, 1.0), kB);
}

TEST(SetDown, CommandedDownIsTheUnionWithinTheSetDownOnly) {
  EXPECT_EQ(commanded_down(kA, kB, 1.0, 0.1, 1.0), kA | kB);
  EXPECT_EQ(commanded_down(kA, kB, 1.0, 0.1, 1.0999), kA | kB);
  EXPECT_EQ(commanded_down(kA, kB, 1.0, 0.1, 1.1), kB);
  EXPECT_EQ(commanded_down(kA, kB, 1.0, 0.1, 7.0), kB);
}

TEST(SetDown, RefusesANegativeOrNonFiniteSetDown) {
  EXPECT_THROW(SetDown(-0.1), std::invalid_argument);
  EXPECT_THROW(SetDown(std::nan("")), std::invalid_argument);
  EXPECT_THROW(SetDown(11.0), std::invalid_argument);
}

TEST(SetDown, CommandsAllocateNothing) {
  SetDown sd(0.1);
  sd.reset(kA);
  const Grounded modes[] = {kA, kB, kC};
  const long before = test::allocations();
  int steps_setting_down = 0;
  for (int k = 0; k < 300; ++k) steps_setting_down += sd.command(0.05 * k, modes[(k / 7) % 3]) != modes[(k / 7) % 3];
  EXPECT_EQ(test::allocations() - before, 0);
  EXPECT_GT(steps_setting_down, 10);  // set-downs did happen
  // The counter is live: an allocation on purpose is counted.
  const long live = test::allocations();
  void* volatile probe = ::operator new(16);  // volatile: not elided
  EXPECT_EQ(test::allocations() - live, 1);
  ::operator delete(probe);
}
