// ControlLoop, KinematicEngine and run_experiment over both models: one typed test suite, instantiated for the
// planar model (Section V's robot) and the 3D model (the handcart robot), as manif runs one suite over every group.
// Its own executable: it replaces the global operator new to count allocations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <chrono>
#include <thread>

#include "snakecpp/control/experiment.hpp"
#include "snakecpp/control/setup.hpp"

#include "allocation_counter.hpp"
using snakecpp::test::allocations;

using namespace snakecpp;

namespace {

/// The config of each model that the suite runs: Section V with the paper's gains (tail-ward), and
/// examples/handcart.toml; `extra` lines "[section]" / "key = value" override it.
template <class Model>
struct Setting;

/// "[control]\nkey = value\n" as dotted-key overrides.
std::vector<config::Override> overrides_of(const std::string& extra) {
  std::vector<config::Override> out;
  std::string section;
  std::size_t at = 0;
  while (at < extra.size()) {
    const std::size_t end = extra.find('\n', at);
    const std::string line = extra.substr(at, end - at);
    at = end == std::string::npos ? extra.size() : end + 1;
    if (line.empty()) continue;
    if (line.front() == '[') {
      section = line.substr(1, line.size() - 2);
    } else {
      const auto eq = line.find(" = ");
      out.emplace_back(section + "." + line.substr(0, eq), line.substr(eq + 3));
    }
  }
  return out;
}

template <>
struct Setting<PlanarModeld> {
  static config::Config config(const std::string& extra = "") {
    return config::load_file(std::string(SNAKECPP_SOURCE_DIR) + "/examples/tracking_paper.toml", overrides_of(extra));
  }
  static LoopSpec<PlanarModeld> spec(const config::Config& c) { return planar_loop_spec(c); }
};

template <>
struct Setting<spatial::SpatialModeld> {
  static config::Config config(const std::string& extra = "") {
    return config::load_file(std::string(SNAKECPP_SOURCE_DIR) + "/examples/handcart.toml", overrides_of(extra));
  }
  static LoopSpec<spatial::SpatialModeld> spec(const config::Config& c) { return spatial_loop_spec(c); }
};

template <class Model>
class ControlLoopTest : public ::testing::Test {
 protected:
  using Traits = ModelTraits<Model>;
  using Loop = ControlLoop<Model>;
  using Engine = KinematicEngine<Model>;
};

using Models = ::testing::Types<PlanarModeld, spatial::SpatialModeld>;
TYPED_TEST_SUITE(ControlLoopTest, Models);

}  // namespace

// Heap allocations over three selections' worth of loop and engine steps after a first one, with the config
// overridden by `extra` (the counter sees every thread's).
template <class Model>
long allocations_over_three_selections(const std::string& extra) {
  using Traits = ModelTraits<Model>;
  const auto cfg = Setting<Model>::config(extra);
  ControlLoop<Model> loop(Setting<Model>::spec(cfg));
  KinematicEngine<Model> engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg), cfg.control.dt);
  typename Traits::Head head;
  typename Traits::Joints q(Traits::joint_count(loop.model()));
  engine.measure(head, q);
  engine.apply(loop.step(head, q).u, loop.record().grounded, cfg.control.dt);  // warm up
  const long before = allocations();
  double sink = 0;
  for (int k = 1; k < 3 * loop.steps_per_mode(); ++k) {
    engine.measure(head, q);
    const auto& r = loop.step(head, q);
    sink += engine.apply(r.u, r.grounded, cfg.control.dt) + r.V_m;
  }
  const long n = allocations() - before;
  EXPECT_TRUE(std::isfinite(sink));
  return n;
}

// After construction neither the loop's step (with its mode selection and the stop rule) nor the engine's step
// touches the heap.
TYPED_TEST(ControlLoopTest, StepAllocatesNothing) {
  EXPECT_EQ(allocations_over_three_selections<TypeParam>("[control]\nreselect_on_stop = true\n"), 0)
      << "heap allocations in the " << TestFixture::Traits::kName << " control step";
}

TYPED_TEST(ControlLoopTest, CounterSeesAllocations) {
  const long before = allocations();
  auto* v = new std::vector<double>(100);
  EXPECT_GT(allocations() - before, 0);
  delete v;
}

// Without stops and without reselect_on_stop, a mode is selected exactly at k mod round(t_sigma / dt) = 0, and the
// record carries the sizes of the model.
TYPED_TEST(ControlLoopTest, SelectsOnTheTSigmaGrid) {
  using Traits = typename TestFixture::Traits;
  const auto cfg = Setting<TypeParam>::config("[control]\nu_lim = 0.0\nreselect_on_stop = false\n");
  typename TestFixture::Loop loop(Setting<TypeParam>::spec(cfg));
  typename TestFixture::Engine engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg), cfg.control.dt);
  typename Traits::Head head;
  typename Traits::Joints q(Traits::joint_count(loop.model()));
  const int spm = loop.steps_per_mode();
  for (int k = 0; k < 2 * spm + 1; ++k) {
    engine.measure(head, q);
    const auto& r = loop.step(head, q);
    EXPECT_EQ(r.selected, k % spm == 0) << "step " << k;
    EXPECT_EQ(r.step, k);
    EXPECT_DOUBLE_EQ(r.t, k * cfg.control.dt);
    EXPECT_EQ(r.phi.size(), Traits::joint_count(loop.model()));
    EXPECT_EQ(r.wheels, Traits::wheel_count(loop.model()));
    EXPECT_FALSE(r.stopped);
    engine.apply(r.u, r.grounded, cfg.control.dt);
  }
}

// [control] selection = "thread": the selection of step j runs on the state at step j, forecast to
// j + steps_per_mode, and applies there (the first at once); between them the mode holds, and each applied mode is
// the one the same workspace chooses from that job, computed here apart from the loop.
TYPED_TEST(ControlLoopTest, ThreadSelectionAppliesEachSelectionOneTSigmaLater) {
  using Traits = typename TestFixture::Traits;
  const auto cfg = Setting<TypeParam>::config("[control]\nu_lim = 0.0\nreselect_on_stop = false\nselection = \"thread\"\n");
  ASSERT_EQ(cfg.control.selection, SelectionTiming::thread);
  typename TestFixture::Loop loop(Setting<TypeParam>::spec(cfg));
  ASSERT_TRUE(loop.selects_in_thread());
  const auto& spec = loop.spec();
  SelectionWorkspace<TypeParam> reference(spec.model, spec.wheel, spec.gains, spec.prediction, spec.support,
                                          loop.steps_per_mode(), cfg.control.dt, spec.modes.size());
  typename TestFixture::Engine engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg), cfg.control.dt);
  typename Traits::Head head;
  typename Traits::Joints q(Traits::joint_count(loop.model()));
  const int spm = loop.steps_per_mode();
  int expected = -1, mode = -1, changes = 0;
  for (int k = 0; k < 4 * spm + 1; ++k) {
    engine.measure(head, q);
    SelectionJob<typename Traits::State> job;
    job.step = k;
    job.t_ref = k * cfg.control.dt;
    job.state = Traits::state(head, q);
    job.current = k > 0 ? mode : -1;
    if (k == 0) expected = reference.run(job, spec.modes, spec.target).mode;  // the first mode applies at once
    const auto& r = loop.step(head, q);
    EXPECT_EQ(r.selected, k % spm == 0) << "step " << k;
    if (k % spm == 0) {
      EXPECT_EQ(r.mode, expected) << "step " << k << ": not the selection of step " << (k == 0 ? 0 : k - spm);
      job.current = r.mode;       // the mode the robot is in until this step's selection applies,
      job.forecast_steps = spm;   // one t_sigma later, from the state forecast to then
      expected = reference.run(job, spec.modes, spec.target).mode;
    } else {
      EXPECT_EQ(r.mode, mode) << "step " << k << ": the mode changed between two selections";
    }
    changes += k > 0 && r.mode != mode;
    mode = r.mode;
    EXPECT_FALSE(r.stopped);
    engine.apply(r.u, r.grounded, cfg.control.dt);
  }
  EXPECT_EQ(loop.selection_timing().skipped, 0);
  EXPECT_EQ(loop.selection_timing().late, 0);
  ASSERT_NE(loop.selection_thread_stats(), nullptr);
  EXPECT_EQ(loop.selection_thread_stats()->jobs, 5);  // the jobs of steps 0, spm, 2 spm, 3 spm and 4 spm
  std::printf("%s: %d mode changes over %d selections\n", Traits::kName, changes, 4);
}

// Under selection = "thread" neither the step (which hands jobs over and applies results) nor the thread's
// selections touch the heap after construction: the counter sees every thread's allocations.
TYPED_TEST(ControlLoopTest, ThreadSelectionAllocatesNothing) {
  EXPECT_EQ(allocations_over_three_selections<TypeParam>("[control]\nreselect_on_stop = true\nselection = \"thread\"\n"), 0)
      << "heap allocations under selection = thread (" << TestFixture::Traits::kName << ")";
}

// reselect_on_stop means one thing for both models: a step that eq. (20) stops runs, in the same step, the best of
// the candidates it does not stop. With u_lim between the smallest input over the candidates and the selected
// mode's, the first step off the target stops without it and runs another mode with it.
TYPED_TEST(ControlLoopTest, ReselectOnStopRunsAnUnstoppedModeInTheSameStep) {
  using Traits = typename TestFixture::Traits;
  const auto probe_cfg = Setting<TypeParam>::config("[control]\nu_lim = 0.0\n");
  typename TestFixture::Loop probe(Setting<TypeParam>::spec(probe_cfg));
  auto s = probe.initial_state();
  s.head(0) += 0.02;  // 2 cm off the target: every mode needs an input
  const auto r0 = probe.step(s.head, Traits::joints(s));
  typename Traits::W w_d, w_d_dot;
  probe.target().at(0.0, w_d, w_d_dot);
  double u_min = 1e300;
  for (const auto& g : probe.modes()) {
    const auto in = probe.controller().input(s.head, Traits::joints(s), g, w_d, w_d_dot);
    if (!in.stopped) u_min = std::min(u_min, in.u.norm());
  }
  const double u_first = r0.u.norm();
  ASSERT_LT(u_min, u_first) << "the test needs a mode with a smaller input than the selected one";
  const double u_lim = 0.5 * (u_min + u_first);
  int reselected_mode = -1;
  // Under selection = "thread" the same: step 0's scheduled job is still in the slot when the stop comes, and a
  // loop in virtual time lets it finish instead of skipping the reselection (which made runs depend on the thread).
  for (const char* timing : {"in_cycle", "thread"}) {
    for (const bool reselect : {false, true}) {
      SCOPED_TRACE(std::string("selection = ") + timing + ", reselect_on_stop = " + (reselect ? "true" : "false"));
      // The paper's rule (handcart.toml scales eq. 20 since 25 Dec; tracking_paper.toml stops).
      const auto cfg = Setting<TypeParam>::config("[control]\nconstraint = \"stop\"\nu_lim = " + std::to_string(u_lim) +
                                                  "\nreselect_on_stop = " + (reselect ? "true" : "false") +
                                                  "\nselection = \"" + timing + "\"\n");
      typename TestFixture::Loop loop(Setting<TypeParam>::spec(cfg));
      const auto& r = loop.step(s.head, Traits::joints(s));
      if (!reselect) {
        EXPECT_TRUE(r.stopped);
        EXPECT_EQ(r.mode, r0.mode);
        EXPECT_EQ(r.u.norm(), 0.0);
      } else {
        EXPECT_FALSE(r.stopped);
        EXPECT_NE(r.mode, r0.mode);
        EXPECT_TRUE(r.selected);
        EXPECT_LE(r.u.norm(), u_lim + 1e-12);
        if (reselected_mode < 0) reselected_mode = r.mode;
        EXPECT_EQ(r.mode, reselected_mode) << "the two timings left the stop for different modes";
      }
    }
  }
}

// constraint = "scale" where eq. (20) never binds (u_lim = 0, off) is the paper's loop: the reference time is t
// and every record is the same as under "stop", bit for bit.
TYPED_TEST(ControlLoopTest, ScaleWithoutABindingLimitIsThePapersLoop) {
  using Traits = typename TestFixture::Traits;
  const auto cfg_stop = Setting<TypeParam>::config("[control]\nu_lim = 0.0\nconstraint = \"stop\"\n");
  const auto cfg_scale = Setting<TypeParam>::config("[control]\nu_lim = 0.0\nconstraint = \"scale\"\n");
  typename TestFixture::Loop a(Setting<TypeParam>::spec(cfg_stop)), b(Setting<TypeParam>::spec(cfg_scale));
  ASSERT_FALSE(a.scales_reference());
  ASSERT_TRUE(b.scales_reference());
  typename Traits::Simulator sa(a.model(), 1), sb(b.model(), 1);
  auto xa = a.initial_state(), xb = b.initial_state();
  const double dt = cfg_stop.control.dt;
  for (int k = 0; k < 2 * a.steps_per_mode() + 1; ++k) {
    const auto& ra = a.step(xa.head, Traits::joints(xa));
    const auto& rb = b.step(xb.head, Traits::joints(xb));
    ASSERT_EQ(rb.t_ref, rb.t) << "step " << k;
    ASSERT_EQ(ra.mode, rb.mode) << "step " << k;
    ASSERT_EQ(ra.u, rb.u) << "step " << k;
    sa.step(xa, ra.u, ra.grounded, dt);
    sb.step(xb, rb.u, rb.grounded, dt);
  }
}

// The reason for constraint = "scale": after a push of the whole robot by 10 cm sideways, the error asks for more
// than u_lim. Eq. (20) then scales u to u_lim (never stops it, never exceeds it), the reference time falls behind and
// catches up, and both control points return to the target: the loop does not latch. With reselect_on_stop the
// step runs a mode whose input is within u_lim instead where there is one, and returns too.
TYPED_TEST(ControlLoopTest, ScaleReturnsToTheTargetAfterAPush) {
  using Traits = typename TestFixture::Traits;
  for (const bool reselect : {false, true}) {
    const auto cfg = Setting<TypeParam>::config(std::string("[control]\nconstraint = \"scale\"\nreselect_on_stop = ") +
                                                (reselect ? "true" : "false") + "\n");
    typename TestFixture::Loop loop(Setting<TypeParam>::spec(cfg));
    typename Traits::Simulator sim(loop.model(), 4);
    auto x = loop.initial_state();
    const double dt = cfg.control.dt, u_lim = cfg.control.gains.u_lim;
    const double t_push = 10.0;
    const int steps = static_cast<int>(std::lround(40.0 / dt));
    int scaled = 0, input_limit = 0;
    double worst_after = 0, lag_end = 0, max_lag = 0, worst_u = 0;
    double settled_at = -1;  // the first time after the push from which both points stay within 1 mm
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt;
      if (std::abs(t - t_push) < 0.5 * dt) x.head(1) += 0.10;
      const auto& r = loop.step(x.head, Traits::joints(x));
      ASSERT_TRUE(r.u.allFinite()) << "step " << k;
      worst_u = std::max(worst_u, r.u.norm());
      scaled += r.status == InputStatus::scaled;
      input_limit += r.status == InputStatus::input_limit;
      max_lag = std::max(max_lag, r.t - r.t_ref);
      ASSERT_GE(r.t - r.t_ref, 0.0) << "the reference time never overtakes t, step " << k;
      const double e = std::max(Traits::head_position_error(r.error), Traits::point_position_error(r.error));
      if (t > t_push) {
        if (e > 1e-3) settled_at = -1;
        else if (settled_at < 0) settled_at = t;
      }
      if (t > 30.0) worst_after = std::max(worst_after, e);
      lag_end = r.t - r.t_ref;
      sim.step(x, r.u, r.grounded, dt);
    }
    std::printf("%s, reselect %d: %d steps scaled, max lag %.3f s, lag at 40 s %.2g s, within 1 mm from %.2f s, "
                "worst error after 30 s %.3g mm\n", Traits::kName, reselect, scaled, max_lag, lag_end, settled_at,
                1e3 * worst_after);
    EXPECT_EQ(input_limit, 0) << "scale never stops an input for u_lim";
    if (!reselect) {
      EXPECT_GT(scaled, 0) << "the push must have asked for more than u_lim for this test to mean anything";
      EXPECT_GT(max_lag, 0.0) << "the reference time fell behind while the input was scaled";
    }
    EXPECT_LE(worst_u, u_lim * (1 + 1e-12));
    EXPECT_LT(lag_end, 1e-3) << "the reference time has caught up";
    EXPECT_GT(settled_at, t_push) << "both points are back within 1 mm and stay there";
    EXPECT_LT(worst_after, 1e-3);
  }
}

// A measured second control point: the controller's error is taken against it. Measured where the forward
// kinematics put it, nothing changes; measured 5 mm off in x, the x error of the point changes by those 5 mm.
TYPED_TEST(ControlLoopTest, MeasuredSecondPointSetsItsError) {
  using Traits = typename TestFixture::Traits;
  const auto cfg = Setting<TypeParam>::config();
  typename TestFixture::Loop a(Setting<TypeParam>::spec(cfg)), b(Setting<TypeParam>::spec(cfg)),
      c(Setting<TypeParam>::spec(cfg));
  const auto& s = a.initial_state();
  const auto w = a.controller().regulated(s.head, Traits::joints(s));
  typename Traits::Point p = w.template tail<Traits::Point::RowsAtCompileTime>();
  const auto ra = a.step(s.head, Traits::joints(s));
  const auto rb = b.step(s.head, Traits::joints(s), p);
  EXPECT_EQ(ra.mode, rb.mode);
  EXPECT_LT((ra.u - rb.u).norm(), 1e-12);
  EXPECT_LT((ra.error - rb.error).norm(), 1e-12);
  p(0) += 0.005;
  const auto rc = c.step(s.head, Traits::joints(s), p);
  const int x_point = Traits::kW / 2;
  EXPECT_NEAR(rc.error(x_point) - ra.error(x_point), -0.005, 1e-12);
  EXPECT_NEAR(rc.w(x_point), ra.w(x_point) + 0.005, 1e-12);
}

// run_experiment writes one flushed row per step with the loop's and the engine's columns; a record of another
// size is refused before anything is written.
TYPED_TEST(ControlLoopTest, RunExperimentWritesEveryRowAndRefusesAForeignRecord) {
  const auto cfg = Setting<TypeParam>::config("[control]\nduration = 1.0\n");
  typename TestFixture::Loop loop(Setting<TypeParam>::spec(cfg));
  typename TestFixture::Engine engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg), cfg.control.dt);
  const std::string path = ::testing::TempDir() + "loop_" + TestFixture::Traits::kName + ".csv";
  {
    LogWriter log(path, experiment_log_layout(loop, engine));
    EXPECT_EQ(run_experiment(loop, engine, log, cfg.steps()), 20);
    StepRecordT<TestFixture::Traits::kW == 6 ? 12 : 6> foreign;
    foreign.phi.setZero(3);
    foreign.u.setZero(3);
    EXPECT_THROW(log.write(foreign), std::invalid_argument);
    log.close();
  }
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 20);
  EXPECT_EQ(header.rfind("t,x_h,y_h,", 0), 0u) << header;
  EXPECT_NE(header.find(",x_k,"), std::string::npos) << "the second point is _k in both models: " << header;
}

// A loop that does not wait (real time) goes on in its mode while a slow selection runs, and applies the result at
// the first step after it came: no step takes anywhere near a selection's time. The horizon of 20 s (400 predicted
// steps per candidate, the 200 Hz case) makes each selection take hundreds of steps' worth of time.
TEST(ControlLoopThread, RealTimeStepsNeverWaitForTheSelection) {
  const auto cfg = Setting<PlanarModeld>::config("[control]\nhorizon = 20.0\nselection = \"thread\"\n");
  ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
  loop.set_selection_waits(false);
  KinematicEngine<PlanarModeld> engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg),
                                       cfg.control.dt);
  Vector3<double> head;
  VectorN<double> q(cfg.robot.n);
  engine.measure(head, q);
  loop.select_first(head, q);  // as snake-controller does before its clock starts
  const int spm = loop.steps_per_mode();
  double slowest = 0;
  int applied_at = -1;
  // Past 4 selection periods the loop goes on until the result comes, for up to 60 s: under a sanitizer (TSan: a
  // selection of 6 s) it comes later than the 4 periods that suffice in a normal build.
  const auto start = std::chrono::steady_clock::now();
  const auto within_a_minute = [&] { return std::chrono::steady_clock::now() - start < std::chrono::seconds(60); };
  for (int k = 0; (k < 4 * spm || within_a_minute()) && applied_at < 0; ++k) {
    engine.measure(head, q);
    const auto t0 = std::chrono::steady_clock::now();
    const auto& r = loop.step(head, q);
    slowest = std::max(slowest, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (k > 0 && r.selected) applied_at = k;
    engine.apply(r.u, r.grounded, cfg.control.dt);
    if (k >= 2 * spm) std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let the late result come
  }
  const SelectionThreadStats* st = loop.selection_thread_stats();
  ASSERT_NE(st, nullptr);
  std::printf("selection: %ld jobs, longest %.1f ms wall, %.1f ms CPU; slowest step %.3f ms; step 0's selection "
              "applied at step %d (due at %d); %ld late steps\n",
              st->jobs, 1e3 * st->max_wall, 1e3 * st->max_cpu, 1e3 * slowest, applied_at, spm,
              loop.selection_timing().late);
  EXPECT_GT(st->max_wall, 0.05) << "the selection is too fast for this test to show anything";
  EXPECT_LT(slowest, 0.1 * st->max_wall) << "a step waited for the selection";
  EXPECT_GT(loop.selection_timing().late, 0);
  EXPECT_GE(applied_at, spm) << "the selection of step 0 applied before it was due";
  EXPECT_EQ(loop.selection_timing().max_late_steps, applied_at - spm);
}
