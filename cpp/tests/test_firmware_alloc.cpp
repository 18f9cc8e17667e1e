// The firmware loop's control cycle allocates nothing after setup: from the return of the clock's wait for cycle k
// to its wait for cycle k+1 (read, pose, controller, lift pattern, write, log row, deadline check).
//
// Counted on the loop's thread only: the emulator's thread stands for the servos, and the log ring's writer thread
// is off the critical path by design (which is why this file has its own counters rather than
// allocation_counter.hpp's, which counts every thread's operator new). Two counters, because Eigen allocates with
// malloc, not operator new: a replaced operator new, and (glibc) malloc / calloc / realloc interposed in front of
// glibc's own. The window and both counters are shown to be live by a run whose pose source allocates in every
// cycle: a check that cannot see an allocation it should see would pass for any loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "snakecpp/io/config/config.hpp"
#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/dynamixel/emulator.hpp"
#include "snakecpp/firmware/emulated_chain.hpp"
#include "snakecpp/firmware/firmware_loop.hpp"
#include "snakecpp/mocap/simulated_pose.hpp"

namespace {
// Plain thread_locals with constant initialisers: static TLS, safe to touch from inside malloc.
thread_local bool g_counting = false;
thread_local std::size_t g_news = 0;
thread_local std::size_t g_mallocs = 0;
// Stores through a volatile keep the compiler from eliding an allocation made on purpose.
void* volatile g_sink = nullptr;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) noexcept {
  if (g_counting) ++g_mallocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) noexcept {
  if (g_counting) ++g_mallocs;
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  if (g_counting) ++g_mallocs;
  return __libc_realloc(p, n);
}
}
constexpr bool kCountsMalloc = true;
#else
constexpr bool kCountsMalloc = false;
#endif

using namespace snakecpp;
using namespace snakecpp::firmware;

namespace {

/// The virtual clock, counting allocations between two waits: from the end of wait(k) to the start of wait(k+1)
/// for warm-up <= k < last (the last cycle is followed by the shutdown, not by a wait).
class CountingClock final : public LoopClock {
 public:
  CountingClock(double dt, dynamixel::Emulator& emu, int warm_up, int last)
      : LoopClock(dt), inner_(dt, emu), warm_up_(warm_up), last_(last) {}
  void resume(double t) override { inner_.resume(t); }
  double wait(int k, const volatile std::sig_atomic_t* stop) override {
    g_counting = false;
    const double late = inner_.wait(k, stop);
    if (k >= warm_up_ && k < last_) {
      ++counted_;
      g_counting = true;
    }
    return late;
  }
  double now() const override { return inner_.now(); }
  bool realtime() const override { return false; }
  /// Cycles counted.
  int counted() const { return counted_; }

 private:
  VirtualClock inner_;
  int warm_up_, last_;
  int counted_ = 0;
};

/// The simulated pose source, plus (when asked) one operator new and one malloc in every observe_joints: the
/// negative control, an allocation known to happen inside the cycle.
class AllocatingSource final : public mocap::HeadPoseSource {
 public:
  AllocatingSource(const config::Config& cfg, const mocap::MocapConfig& mocap, bool allocate)
      : inner_(cfg, mocap), allocate_(allocate) {}
  bool wait_ready(double timeout_s, const volatile std::sig_atomic_t* stop) override {
    return inner_.wait_ready(timeout_s, stop);
  }
  void start(const VectorN<double>& phi, double now) override { inner_.start(phi, now); }
  void observe_joints(const VectorN<double>& phi, double now) override {
    if (allocate_) {
      g_sink = ::operator new(32);
      ::operator delete(g_sink);
      g_sink = std::malloc(32);
      std::free(g_sink);
    }
    inner_.observe_joints(phi, now);
  }
  void commanded(const Grounded& grounded) override { inner_.commanded(grounded); }
  const mocap::PoseSample& latest() const override { return inner_.latest(); }
  double slip() const override { return inner_.slip(); }
  const char* name() const override { return inner_.name(); }
  std::size_t rejected() const override { return inner_.rejected(); }
  const char* last_reject() const override { return inner_.last_reject(); }

 private:
  mocap::SimulatedPoseSource inner_;
  bool allocate_;
};

struct Counts {
  std::size_t news = 0;     ///< operator new calls in the counted cycles
  std::size_t mallocs = 0;  ///< malloc / calloc / realloc calls in them (glibc; operator new's own included)
  int cycles = 0;           ///< cycles counted
};

/// Runs 2 s of the paper's experiment (40 cycles, no homing) on the emulated chain; returns the allocations
/// counted in cycles 5..38. `extra_control`: more [control] lines (`duration` then replaces the 2 s); `extra`:
/// more tables.
Counts cycle_allocations(const std::string& name, const std::string& extra_bus, bool allocating_source = false,
                         const std::string& extra_control = "", const std::string& extra = "") {
  const std::string dir = ::testing::TempDir() + "fw_alloc_" + name;
  std::filesystem::create_directories(dir);
  const std::string duration = extra_control.find("duration") == std::string::npos ? "duration = 2.0\n" : "";
  const config::Config cfg = config::parse("[robot]\nn = 9\n[control]\n" + duration + extra_control +
                                           "[bus]\nhoming = false\n" + extra_bus + extra);
  BusConfig bus_cfg = cfg.bus;
  bus_cfg.latency_allowance = bus_cfg.emulator_latency_allowance;
  const JointMap map(cfg.robot.n, bus_cfg);
  const dynamixel::EmulatorOptions eo = emulator_options(bus_cfg, true);
  dynamixel::Emulator emu(eo);
  place_start_shape(emu, map, cfg.initial.phi, eo.ids);
  dynamixel::Bus bus;
  bus.open(emu.port_path(), bus_options(bus_cfg));
  JointBus joints(bus, map, bus_cfg);
  AllocatingSource source(cfg, cfg.mocap, allocating_source);
  const int steps = cfg.steps();
  CountingClock clock(cfg.control.dt, emu, 5, steps - 1);
  FirmwareLoop fw(cfg, bus_cfg, cfg.mocap, joints, source, clock, dir);
  g_news = 0;
  g_mallocs = 0;
  const LoopResult r = fw.run();
  g_counting = false;
  Counts c{g_news, g_mallocs, clock.counted()};
  EXPECT_EQ(r.cause, StopCause::kFinished) << r.message;
  EXPECT_EQ(r.steps_done, steps);
  EXPECT_EQ(c.cycles, steps - 1 - 5);  // the window was open in every cycle but the first five and the last
  return c;
}

}  // namespace

TEST(FirmwareLoopAlloc, CycleDoesNotAllocateWithTheLogRing) {
  const Counts c = cycle_allocations("ring", "");
  EXPECT_EQ(c.news, 0u);
  EXPECT_EQ(c.mallocs, 0u);
}

TEST(FirmwareLoopAlloc, CycleDoesNotAllocateWithTheInlineLog) {
  const Counts c = cycle_allocations("inline", "log_thread = false\n");
  EXPECT_EQ(c.news, 0u);
  EXPECT_EQ(c.mallocs, 0u);
}

/// The steps of `dir`/log.csv whose mode differs from the step before.
std::vector<int> switch_steps(const std::string& dir) {
  std::ifstream in(dir + "/log.csv");
  std::string line, prev;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) header.push_back(c);
  }
  const auto col = std::find(header.begin(), header.end(), "grounded") - header.begin();
  std::vector<int> out;
  for (int k = 0; std::getline(in, line); ++k) {
    std::stringstream ss(line);
    std::string c;
    for (long i = 0; i <= col; ++i) std::getline(ss, c, ',');
    if (k > 0 && c != prev) out.push_back(k);
    prev = c;
  }
  return out;
}

TEST(FirmwareLoopAlloc, CycleDoesNotAllocateThroughASetDown) {
  // [modes] set_down at the switches of a 0.5 s mode period over 3 s (the kinematic run switches at step 40): the
  // union's lift shape is solved in the cycle too.
  const Counts c = cycle_allocations("set_down", "", false, "duration = 3.0\nt_sigma = 0.5\n",
                                     "[modes]\nset_down = 0.15\n");
  EXPECT_EQ(c.news, 0u);
  EXPECT_EQ(c.mallocs, 0u);
  // The window saw a switch (cycles 5..58 counted; a set-down lasts 3 cycles).
  int seen = 0;
  for (int k : switch_steps(::testing::TempDir() + "fw_alloc_set_down")) seen += k >= 5 && k + 2 <= 58;
  EXPECT_GE(seen, 1);
}

TEST(FirmwareLoopAlloc, TheWindowSeesAnAllocationInEveryCycle) {
  // One operator new and one malloc per counted cycle, inside it: each must be seen exactly once per cycle (the
  // operator new goes through malloc, hence two mallocs).
  const Counts c = cycle_allocations("control", "", true);
  EXPECT_EQ(c.news, static_cast<std::size_t>(c.cycles));
  if (kCountsMalloc) EXPECT_EQ(c.mallocs, 2 * static_cast<std::size_t>(c.cycles));
}

TEST(FirmwareLoopAlloc, TheCountersCount) {
  // Direct calls (a new-expression could be elided) while counting, and none while not.
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  g_sink = ::operator new(16);
  g_counting = false;
  ::operator delete(g_sink);
  g_sink = ::operator new(16);
  ::operator delete(g_sink);
  EXPECT_EQ(g_news, 1u);
  if (kCountsMalloc) {
    g_mallocs = 0;
    g_counting = true;
    g_sink = std::malloc(16);
    g_sink = std::realloc(g_sink, 64);
    g_counting = false;
    std::free(g_sink);
    EXPECT_EQ(g_mallocs, 2u);
  }
}
