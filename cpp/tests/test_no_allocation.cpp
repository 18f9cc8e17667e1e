// The control step allocates nothing after setup: a counting global operator new around the calls.
#include <gtest/gtest.h>


#include "snakecpp/control_loop.hpp"
#include "snakecpp/controller.hpp"
#include "snakecpp/kinematic_simulator.hpp"
#include "snakecpp/modes.hpp"

// Counting allocator for this test binary: the step under test must not touch the heap.
#include "allocation_counter.hpp"
using snakecpp::test::allocations;
#include "paper_setting.hpp"

using namespace snakecpp;

TEST(NoAllocation, ControllerStepModeCostAndSimulatorStep) {
  PlanarModeld m(9, test::kL);
  ControllerGains g;
  g.ku << 0.6, 0.8, 0.3;  // every gradient term on
  TwoPointController c(m, 8, g);
  KinematicSimulator sim(m, 4);
  const auto modes = candidate_modes(9, 8, ModeRules{});
  RobotState s{Vector3<double>(0, 0, kPi<double>), test::paper_phi()};
  Vector6<double> w_d = c.regulated(s.head, s.phi), w_d_dot = Vector6<double>::Constant(0.001);
  // Warm up once (first use may size internal buffers), then count.
  c.input(s.head, s.phi, modes[0], w_d, w_d_dot);
  const long before = allocations();
  double sink = 0;
  for (int k = 0; k < 200; ++k) {
    const Grounded& mode = modes[k % modes.size()];
    const ControlInput in = c.input(s.head, s.phi, mode, w_d, w_d_dot);
    sink += in.u.sum() + c.mode_cost(s.head, s.phi, mode);
    sink += sim.step(s, in.u, mode, 0.05);
  }
  EXPECT_EQ(allocations() - before, 0) << "heap allocations in the control step";
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, CounterSeesAllocations) {
  // The counter works: a std::vector does allocate.
  const long before = allocations();
  std::vector<double>* v = new std::vector<double>(100);
  EXPECT_GT(allocations() - before, 0);
  delete v;
}
