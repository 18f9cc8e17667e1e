// The 3D control step allocates nothing after setup: a counting global operator new around the calls
// (its own executable, because it replaces operator new).
#include <gtest/gtest.h>


#include "snakecpp/spatial/spatial_loop.hpp"
#include "snakecpp/spatial/spatial_modes.hpp"

// Counting allocator for this test binary: the step under test must not touch the heap.
#include "allocation_counter.hpp"
using snakecpp::test::allocations;

using namespace snakecpp;
using namespace snakecpp::spatial;

TEST(SpatialNoAllocation, ControllerModeSelectionSimulatorAndLoopStep) {
  SpatialModeld m(15, 0.0685, 3, 3);
  SpatialGains g;
  g.ku << 0.6, 1.0, 1.0;  // every gradient term on
  JointVector<double> q = JointVector<double>::Zero(21);
  for (int i = 3; i < 12; ++i) q(i) = 0.2 + 0.05 * (i % 3);
  q(15) = -0.5;
  q(17) = 0.5;
  q(18) = 0.5;
  q(20) = -0.5;
  const SpatialState s0{m.place(Vector3<double>(0, 0, 0), q), q};
  const auto modes = spatial_candidate_modes(m, SpatialModeRules{});
  Vector12<double> w0 = m.regulated(s0.head, s0.phi_bar), w1 = w0;
  w1(0) += 0.1;
  w1(6) += 0.1;
  SpatialController c(m, g);
  SpatialSimulator sim(m, 4);
  SpatialLoop loop(m, g, modes, SpatialTarget(w0, {10.0}, {w1}), s0, {0.05, 1.0, 4, true});
  SpatialState s = s0;
  Vector12<double> w_d_dot = Vector12<double>::Constant(0.001);
  // Warm up once, then count.
  c.input(s.head, s.phi_bar, modes[0], w0, w_d_dot);
  loop.step();
  const long before = allocations();
  double sink = 0;
  for (int k = 0; k < 100; ++k) {
    const Grounded& mode = modes[k % modes.size()];
    const SpatialControlInput& in = c.input(s.head, s.phi_bar, mode, w0, w_d_dot);
    sink += in.u.sum() + c.mode_cost(s.head, s.phi_bar, mode);
    sink += sim.step(s, in.u, mode, 0.05);
    sink += loop.step().V_m;
  }
  sink += c.select_mode(s.head, s.phi_bar, modes).second;
  EXPECT_EQ(allocations() - before, 0) << "heap allocations in the 3D control step";
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(SpatialNoAllocation, CounterSeesAllocations) {
  const long before = allocations();
  std::vector<double>* v = new std::vector<double>(100);
  EXPECT_GT(allocations() - before, 0);
  delete v;
}
