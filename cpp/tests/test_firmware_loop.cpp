// The firmware loop against the in-process emulated bus (a real pty, virtual time): tracking against the kinematic
// experiment, the start-up checks, and the safe stop on every kind of trouble.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <pthread.h>
#include <signal.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "snakecpp/io/config/config.hpp"
#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/dynamixel/emulator.hpp"
#include "snakecpp/firmware/emulated_chain.hpp"
#include "snakecpp/firmware/firmware_loop.hpp"
#include "snakecpp/mocap/simulated_pose.hpp"
#include "snakecpp/control/experiment.hpp"
#include "snakecpp/control/setup.hpp"

using namespace snakecpp;
using namespace snakecpp::firmware;
using namespace snakecpp::mocap;

namespace {

/// The paper's Section V experiment, cut to `duration` seconds, plus `extra` TOML.
std::string paper_config(double duration, const std::string& extra = "") {
  std::ostringstream s;
  s << "[robot]\nn = 9\n[control]\nduration = " << duration << "\n" << extra;
  return s.str();
}

struct LoopRun {
  LoopResult result;
  std::vector<dynamixel::ServoState> servos;
  std::string dir;
  std::vector<std::vector<double>> rows;  // log.csv numeric columns (text columns as NaN)
  std::vector<std::string> header;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) out.push_back(c);
  return out;
}

void read_log(LoopRun& r) {
  std::ifstream in(r.dir + "/log.csv");
  std::string line;
  std::getline(in, line);
  r.header = split(line);
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (const auto& c : split(line)) {
      char* end = nullptr;
      const double x = std::strtod(c.c_str(), &end);
      v.push_back(*end ? std::nan("") : x);
    }
    r.rows.push_back(v);
  }
}

/// Rows of `dir`/faults.csv whose outcome column is `outcome`.
int fault_rows(const std::string& dir, const std::string& outcome) {
  std::ifstream in(dir + "/faults.csv");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    n += f.size() > 3 && f[3] == outcome;
  }
  return n;
}

int column(const LoopRun& r, const std::string& name) {
  for (std::size_t i = 0; i < r.header.size(); ++i)
    if (r.header[i] == name) return static_cast<int>(i);
  return -1;
}

/// A stall of the controller process (descheduled on a loaded machine) just as a signal arrives: at step `at`
/// the emulated servos run `seconds` on before `*flag` is set to `sig`.
struct Stall {
  int at = -1;                              ///< step whose wait stalls
  double seconds = 0;                       ///< how long the servos hear nothing
  volatile std::sig_atomic_t* flag = nullptr;  ///< the loop's stop flag
  int sig = SIGINT;                         ///< the signal that arrives
};

/// The virtual clock, with an optional Stall.
class StallingClock final : public LoopClock {
 public:
  StallingClock(double dt, dynamixel::Emulator& emu, const Stall* stall)
      : LoopClock(dt), inner_(dt, emu), emu_(emu), stall_(stall) {}
  void resume(double t) override { inner_.resume(t); }
  double wait(int k, const volatile std::sig_atomic_t* stop) override {
    const double late = inner_.wait(k, stop);
    if (stall_ && k == stall_->at) {
      emu_.advance(stall_->seconds);
      *stall_->flag = stall_->sig;
    }
    return late;
  }
  double now() const override { return inner_.now(); }
  bool realtime() const override { return false; }

 private:
  VirtualClock inner_;
  dynamixel::Emulator& emu_;
  const Stall* stall_;
};

/// Runs the loop on an emulated chain with `faults`; `emu_ids` overrides the emulated IDs (default: [bus] ids).
LoopRun run_loop(const std::string& name, const std::string& text, const dynamixel::FaultConfig& faults = {},
             std::vector<int> emu_ids = {}, const volatile std::sig_atomic_t* stop = nullptr,
             bool place_initial_shape = true, std::vector<std::pair<int, int>> models = {},
             std::vector<std::pair<int, double>> positions = {}, const Stall* stall = nullptr,
             double reboot_time = dynamixel::EmulatorOptions{}.reboot_time) {
  LoopRun run;
  run.dir = ::testing::TempDir() + "fw_" + name;
  std::filesystem::create_directories(run.dir);
  const config::Config cfg = config::parse(text);
  BusConfig bus_cfg = cfg.bus;
  bus_cfg.latency_allowance = bus_cfg.emulator_latency_allowance;  // as snake-controller --emulate does
  const mocap::MocapConfig& mocap = cfg.mocap;
  const JointMap map(cfg.robot.n, bus_cfg);
  dynamixel::EmulatorOptions eo = emulator_options(bus_cfg, true);
  if (!emu_ids.empty()) eo.ids = emu_ids;
  eo.faults = faults;
  eo.models = models;
  eo.reboot_time = reboot_time;
  dynamixel::Emulator emu(eo);
  if (place_initial_shape) place_start_shape(emu, map, cfg.initial.phi, eo.ids);
  for (const auto& p : positions) emu.set_position(p.first, p.second);
  dynamixel::Bus bus;
  bus.open(emu.port_path(), bus_options(bus_cfg));
  JointBus joints(bus, map, bus_cfg);
  SimulatedPoseSource source(cfg, mocap);
  StallingClock clock(cfg.control.dt, emu, stall);
  FirmwareLoop fw(cfg, bus_cfg, mocap, joints, source, clock, run.dir);
  run.result = fw.run(stall ? stall->flag : stop);
  emu.advance(bus_cfg.watchdog + 0.05);  // a servo the safe stop could not reach: its watchdog stops it
  run.servos = emu.states();
  read_log(run);
  return run;
}

void expect_safe(const LoopRun& r) {
  for (const auto& s : r.servos) {
    if (s.present) EXPECT_FALSE(s.torque) << "servo " << s.id << " still has torque on";
    // A velocity-mode servo left with a goal moves again at it as soon as its torque (or an expired watchdog's
    // hold) is released: the safe stop must leave 0.
    if (s.present && s.mode == dynamixel::xh430::kVelocityMode)
      EXPECT_EQ(s.goal_velocity, 0) << "servo " << s.id << " keeps Goal Velocity " << s.goal_velocity;
    EXPECT_NEAR(s.velocity_rad_s, 0.0, 1e-12) << "servo " << s.id << " still moves";
  }
  // The log is complete up to the stop: one row per completed step, t = k dt.
  ASSERT_EQ(static_cast<int>(r.rows.size()), r.result.steps_done);
  for (std::size_t k = 0; k < r.rows.size(); ++k) EXPECT_NEAR(r.rows[k][0], 0.05 * static_cast<double>(k), 1e-9);
}

}  // namespace

namespace {

/// How a firmware run `r` of config `text` differs from the same config's ControlLoop in ideal kinematics.
struct KinematicGap {
  double worst_e = 0;    ///< largest |e_i| of the firmware run
  double e_gap = 0;      ///< largest |e_i - e_i of the kinematic run|
  double phi_gap = 0;    ///< largest |phi_i - phi_i of the kinematic run| [rad]
  int mode_steps_differ = 0;  ///< steps whose modes differ
};

KinematicGap compare_with_kinematics(const LoopRun& r, const std::string& text) {
  const config::Config cfg = config::parse(text);
  ControlLoop<PlanarModeld> loop(planar_loop_spec(cfg));
  KinematicEngine<PlanarModeld> engine(loop.model(), loop.initial_state(), kinematic_engine_options(cfg),
                                       cfg.control.dt);
  KinematicGap g;
  const int e0 = column(r, "e_0"), phi0 = column(r, "phi_0"), mode = column(r, "mode");
  EXPECT_GE(e0, 0);
  EXPECT_GE(mode, 0);
  Vector3<double> head;
  VectorN<double> phi(cfg.robot.n);
  for (int k = 0; k < cfg.steps() && k < static_cast<int>(r.rows.size()); ++k) {
    engine.measure(head, phi);
    const StepRecord& rec = loop.step(head, phi);
    engine.apply(rec.u, rec.grounded, cfg.control.dt);
    for (int i = 0; i < 6; ++i) {
      g.worst_e = std::max(g.worst_e, std::abs(r.rows[k][e0 + i]));
      g.e_gap = std::max(g.e_gap, std::abs(r.rows[k][e0 + i] - rec.error(i)));
    }
    for (int i = 0; i < 9; ++i) g.phi_gap = std::max(g.phi_gap, std::abs(r.rows[k][phi0 + i] - rec.phi(i)));
    g.mode_steps_differ += static_cast<int>(r.rows[k][mode]) != rec.mode;
  }
  return g;
}

}  // namespace

TEST(FirmwareLoop, TracksLikeTheKinematicExperiment) {
  const std::string text = paper_config(6.0);
  LoopRun r = run_loop("track", text);
  ASSERT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
  EXPECT_EQ(r.result.steps_done, 120);
  expect_safe(r);
  const KinematicGap g = compare_with_kinematics(r, text);
  // Servo model: velocity steps of 0.024 rad/s and position steps of 1.5 mrad. Measured: errors of a few mm /
  // mrad against exact tracking in ideal kinematics.
  std::printf("firmware vs kinematic over 6 s: max |e| = %.4g, max |e - e_sim| = %.4g, max |phi - phi_sim| = %.4g\n",
              g.worst_e, g.e_gap, g.phi_gap);
  EXPECT_LT(g.e_gap, 0.01);
  EXPECT_LT(g.phi_gap, 0.05);
  EXPECT_FALSE(r.result.selection.in_thread);
  // Bytes per cycle: Fast Sync Read request (14 + 17) + reply (8 + 17 x 10: Bus Watchdog, Hardware Error Status
  // and Present Position of each servo) + Sync Write (14 + 17 x 5).
  EXPECT_NEAR(r.result.bytes_written_per_cycle, 31 + 99, 2.0);
  EXPECT_NEAR(r.result.bytes_read_per_cycle, 8 + 17 * 10, 2.0);
}

// [control] selection = "thread" with the predictive selection, in virtual time: the loop waits for each result at
// its step, so the firmware run makes the kinematic loop's choices under the same timing (the same modes at every
// step of 6 s, three selections), within the servo model's share of the tracking.
TEST(FirmwareLoop, ThreadSelectionTracksLikeTheKinematicExperimentWithTheSameTiming) {
  const std::string text = paper_config(6.0, "selection = \"thread\"\nhorizon = 2.0\n");
  LoopRun r = run_loop("track_thread", text);
  ASSERT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
  EXPECT_EQ(r.result.steps_done, 120);
  expect_safe(r);
  const KinematicGap g = compare_with_kinematics(r, text);
  std::printf("firmware vs kinematic, selection in its thread, over 6 s: max |e - e_sim| = %.4g, max |phi - phi_sim| = "
              "%.4g, %d steps in other modes; %ld jobs, longest %.1f ms\n",
              g.e_gap, g.phi_gap, g.mode_steps_differ, r.result.selection.thread.jobs,
              1e3 * r.result.selection.thread.max_wall);
  EXPECT_EQ(g.mode_steps_differ, 0);
  EXPECT_LT(g.e_gap, 0.01);
  EXPECT_LT(g.phi_gap, 0.05);
  EXPECT_TRUE(r.result.selection.in_thread);
  EXPECT_EQ(r.result.selection.thread.jobs, 3);  // the jobs of t = 0, 2 and 4 s
  EXPECT_EQ(r.result.selection.timing.late, 0);
  EXPECT_EQ(r.result.selection.timing.skipped, 0);
}

TEST(FirmwareLoop, RefusesToStartWithoutEveryServo) {
  std::vector<int> ids;
  for (int id = 1; id <= 16; ++id) ids.push_back(id);  // servo 17 (joint 17, phi_8) is missing
  LoopRun r = run_loop("missing", paper_config(1.0), {}, ids);
  EXPECT_EQ(r.result.cause, StopCause::kStartRefused);
  EXPECT_NE(r.result.message.find("joint 17"), std::string::npos) << r.result.message;
  EXPECT_EQ(r.result.steps_done, 0);
  for (const auto& s : r.servos) EXPECT_FALSE(s.torque);
}

TEST(FirmwareLoop, RefusesAnotherServoModelWithoutEnablingTorque) {
  // 350: the XL-320, a servo of another control table.
  LoopRun r = run_loop("model", paper_config(1.0), {}, {}, nullptr, true, {{6, 350}});
  EXPECT_EQ(r.result.cause, StopCause::kWrongModel) << r.result.message;
  EXPECT_EQ(exit_code(r.result.cause), 12);
  for (const char* word : {"servo 6", "joint 6", "model number 350", "XH430-V350-R's control table",
                           "XH430-V350 (1040)", "XM430-W350 (1020)", "XL430-W250 (1060)"})
    EXPECT_NE(r.result.message.find(word), std::string::npos) << word << " not in: " << r.result.message;
  EXPECT_EQ(r.result.steps_done, 0);
  for (const auto& s : r.servos) {
    EXPECT_EQ(s.torque_enables, 0u) << "servo " << s.id;
    EXPECT_FALSE(s.torque);
  }
  EXPECT_EQ(r.servos[5].model_number, 350);
}

TEST(FirmwareLoop, RunsOnAChainOfTheModelsThatShareTheControlTable) {
  // An XM430-W350 (1020), an XH430-W350 (1000) and an XL430-W250 (1060) among the XH430-V350-Rs.
  LoopRun r = run_loop("models", paper_config(1.0), {}, {}, nullptr, true, {{6, 1020}, {7, 1000}, {9, 1060}});
  EXPECT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
  EXPECT_EQ(r.result.steps_done, r.result.steps_planned);
  EXPECT_EQ(r.servos[5].model_number, 1020);
  for (const auto& s : r.servos) EXPECT_FALSE(s.torque) << "servo " << s.id;  // the safe stop at the end
}

TEST(FirmwareLoop, RefusesToStartAwayFromTheInitialShape) {
  LoopRun r = run_loop("shape", paper_config(1.0, "[bus]\nhoming = false\n"), {}, {}, nullptr,
                       /*place_initial_shape=*/false);
  EXPECT_EQ(r.result.cause, StopCause::kStartRefused);
  EXPECT_NE(r.result.message.find("start_tolerance"), std::string::npos) << r.result.message;
  for (const auto& s : r.servos) EXPECT_FALSE(s.torque);
}

TEST(FirmwareLoop, RetriesDroppedAndCorruptReplies) {
  dynamixel::FaultConfig f;
  f.drop = 0.03;
  f.crc = 0.03;
  f.garbage = 0.03;
  f.seed = 7;
  LoopRun r = run_loop("retry", paper_config(3.0), f);
  ASSERT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
  EXPECT_GT(r.result.bus_stats.retries, 0u);
  EXPECT_GT(r.result.faults, 0);
  expect_safe(r);
}

TEST(FirmwareLoop, LostServoStopsSafely) {
  dynamixel::FaultConfig f;
  f.vanish.push_back({5, 1.0});
  LoopRun r = run_loop("vanish", paper_config(3.0), f);
  EXPECT_EQ(r.result.cause, StopCause::kServoLost) << r.result.message;
  EXPECT_NE(r.result.message.find("servo 5"), std::string::npos) << r.result.message;
  // The emulator's clock runs from before the homing move (its settling cycles), the experiment's from after it.
  EXPECT_GT(r.result.homing.steps, 0);
  EXPECT_NEAR(r.result.steps_done, 20 - r.result.homing.steps, 1);
  expect_safe(r);
  EXPECT_FALSE(r.servos[4].present);
  EXPECT_TRUE(r.servos[4].watchdog_error);  // unreachable: its bus watchdog stopped it
}

TEST(FirmwareLoop, OverloadStopsSafely) {
  dynamixel::FaultConfig f;
  f.overload.push_back({7, 1.0});
  LoopRun r = run_loop("overload", paper_config(3.0), f);
  EXPECT_EQ(r.result.cause, StopCause::kHardwareError) << r.result.message;
  EXPECT_NE(r.result.message.find("servo 7"), std::string::npos) << r.result.message;
  expect_safe(r);
}

TEST(FirmwareLoop, StalePoseStopsSafely) {
  LoopRun r = run_loop("stale", paper_config(3.0, "[mocap]\nfreeze_at = 1.0\nstale_timeout = 0.12\n"));
  EXPECT_EQ(r.result.cause, StopCause::kStalePose) << r.result.message;
  EXPECT_NEAR(r.result.steps_done, 22, 1);  // poses from t >= 1.0 are frozen (last 0.95); at t = 1.10 it is 0.15 s old
  expect_safe(r);
}

TEST(FirmwareLoop, StopFlagStopsSafely) {
  // The flag is set as snake-controller sets it: by a SIGTERM handler (no SA_RESTART) on the thread that runs the
  // loop. A volatile sig_atomic_t is safe against a handler on its own thread only; written from another thread it
  // is a data race (TSan reported one when this test's helper thread wrote the flag itself).
  static volatile std::sig_atomic_t flag = 0;
  flag = 0;
  struct sigaction sa {}, previous {};
  sa.sa_handler = [](int sig) { flag = sig; };
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  ASSERT_EQ(sigaction(SIGTERM, &sa, &previous), 0);
  const pthread_t loop_thread = pthread_self();
  std::thread t([loop_thread] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    pthread_kill(loop_thread, SIGTERM);
  });
  LoopRun r = run_loop("signal", paper_config(120.0), {}, {}, &flag);
  t.join();
  sigaction(SIGTERM, &previous, nullptr);
  EXPECT_EQ(r.result.cause, StopCause::kSigterm) << r.result.message;
  EXPECT_GT(r.result.steps_done, 0);
  EXPECT_LT(r.result.steps_done, 2400);
  expect_safe(r);
}

TEST(FirmwareLoop, SignalDuringAStallStillZeroesEveryGoalVelocity) {
  // The intermittent failure of test_signal_stops_safely on a loaded machine, made deterministic: the process is
  // descheduled longer than [bus] watchdog (0.1 s) when SIGINT arrives, so every servo's Bus Watchdog expires
  // with the last cycle's yaw velocities in Goal Velocity, and goals are read-only from then on: the safe stop's
  // Sync Write of zeros is refused without a word (no status reply). The read-back must catch and fix it.
  static volatile std::sig_atomic_t flag = 0;
  flag = 0;
  Stall stall;
  stall.at = 21;
  stall.seconds = 0.2;
  stall.flag = &flag;
  // No homing move: its cycles run on the same clock and would count as the first steps.
  LoopRun r = run_loop("stall_signal", paper_config(120.0, "[bus]\nhoming = false\n"), {}, {}, nullptr, true, {}, {},
                       &stall);
  EXPECT_EQ(r.result.cause, StopCause::kSigint) << r.result.message;
  EXPECT_EQ(r.result.steps_done, 21);
  expect_safe(r);
  // The stall did hit servos with a velocity goal (else this test shows nothing): the safe stop found their
  // watchdog expired and cleared it once their torque was off.
  const std::vector<int> yaw = {1, 3, 5, 7, 9, 11, 13, 15, 17};
  const SafeStopReport& ss = r.result.safe_stop;
  EXPECT_EQ(ss.watchdog_expired.size(), 17u);  // every servo heard nothing for 0.2 s
  EXPECT_FALSE(ss.watchdog_cleared.empty());
  for (int id : ss.watchdog_cleared) EXPECT_EQ(id % 2, 1) << "only yaw servos need it: " << id;
  EXPECT_EQ(ss.velocity_confirmed, yaw);
  EXPECT_TRUE(ss.velocity_unconfirmed.empty());
  EXPECT_EQ(ss.confirmed.size(), 17u);
  for (const auto& s : r.servos) EXPECT_EQ(s.goal_velocity, 0) << "servo " << s.id;
}

TEST(FirmwareLoop, SafeStopRetriesALostAcknowledgement) {
  // Torque off and the Goal Velocity read-back are tried again in later rounds: a dropped or corrupted reply does
  // not leave a servo unconfirmed; a servo that is gone costs at most kSafeStopBudgetS and is reported, with why.
  const config::Config cfg = config::parse(paper_config(1.0));
  BusConfig bus_cfg = cfg.bus;
  bus_cfg.latency_allowance = bus_cfg.emulator_latency_allowance;
  const JointMap map(cfg.robot.n, bus_cfg);
  dynamixel::Emulator emu(emulator_options(bus_cfg, true));
  dynamixel::Bus bus;
  bus.open(emu.port_path(), bus_options(bus_cfg));
  JointBus joints(bus, map, bus_cfg);
  joints.start();
  VectorN<double> u = VectorN<double>::Constant(9, 0.3);
  ASSERT_TRUE(joints.write(u, VectorN<double>::Zero(8)).ok());
  emu.advance(0.01);
  emu.set_absent(17, true);                          // yaw joint 8 is gone
  emu.inject(dynamixel::FaultKind::kDrop, 1);        // servo 1's first acknowledgement (Goal Velocity 0) is lost
  emu.inject(dynamixel::FaultKind::kCrc, 1);         // and its next reply (torque off) garbled
  const SafeStopReport rep = joints.safe_stop();
  std::vector<int> all(17);
  for (int i = 0; i < 17; ++i) all[static_cast<std::size_t>(i)] = i + 1;
  all.pop_back();
  EXPECT_EQ(rep.confirmed, all);
  EXPECT_EQ(rep.unconfirmed, std::vector<int>{17});
  EXPECT_EQ(rep.velocity_confirmed, (std::vector<int>{1, 3, 5, 7, 9, 11, 13, 15}));
  EXPECT_EQ(rep.velocity_unconfirmed, std::vector<int>{17});
  EXPECT_TRUE(rep.watchdog_cleared.empty());
  EXPECT_TRUE(rep.watchdog_expired.empty());
  ASSERT_EQ(rep.reasons.size(), 1u);
  EXPECT_EQ(rep.reasons[0].first, 17);
  EXPECT_NE(rep.reasons[0].second.find("servo 17: timeout"), std::string::npos) << rep.reasons[0].second;
  EXPECT_GE(rep.seconds, JointBus::kSafeStopBudgetS);  // it kept trying for its whole budget
  for (int id = 1; id <= 16; ++id) {
    EXPECT_FALSE(emu.state(id).torque) << "servo " << id;
    EXPECT_EQ(emu.state(id).goal_velocity, 0) << "servo " << id;
  }
}

/// The 17 servos of the paper's robot on an in-process emulator (virtual time), started, with every yaw joint
/// driven at 0.3 rad/s: what a safe stop in the middle of a run finds. `latency_allowance` [s] is the driver's.
struct StartedRobot {
  explicit StartedRobot(double latency_allowance) {
    const config::Config cfg = config::parse(paper_config(1.0));
    bus_cfg = cfg.bus;
    bus_cfg.latency_allowance = latency_allowance;
    emu = std::make_unique<dynamixel::Emulator>(emulator_options(bus_cfg, true));
    bus.open(emu->port_path(), bus_options(bus_cfg));
    joints = std::make_unique<JointBus>(bus, JointMap(cfg.robot.n, bus_cfg), bus_cfg);
    joints->start();
    EXPECT_TRUE(joints->write(VectorN<double>::Constant(9, 0.3), VectorN<double>::Zero(8)).ok());
    emu->advance(0.01);
  }
  /// The emulated bus stalls from now until `release` is set, at least `seconds`: its thread holds the emulator's
  /// lock (it hears nothing and answers nothing; the bytes sent meanwhile wait in the pty) and then finds every
  /// servo's Bus Watchdog past its interval, as the standalone emulator does after SIGSTOP and SIGCONT.
  std::thread stall(double seconds, const std::atomic<bool>* release = nullptr) {
    holding = false;
    std::thread t([this, seconds, release] {
      emu->with_chain([&](dynamixel::ServoChain& c) {
        holding = true;
        const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (std::chrono::steady_clock::now() < until || (release && !*release))
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        for (std::size_t i = 0; i < c.size(); ++i) c.at(i).expire_watchdog();
        return 0;
      });
    });
    while (!holding) std::this_thread::yield();
    return t;
  }
  BusConfig bus_cfg;
  std::unique_ptr<dynamixel::Emulator> emu;
  dynamixel::Bus bus;
  std::unique_ptr<JointBus> joints;
  std::atomic<bool> holding{false};  ///< the stall's thread holds the emulator's lock
};

const std::vector<int> kAllIds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17};
const std::vector<int> kYawIds = {1, 3, 5, 7, 9, 11, 13, 15, 17};

TEST(FirmwareLoop, SafeStopOutlastsAHalfSecondBusStall) {
  // Issue 16: the bus stalls for 0.5 s (the standalone emulator SIGSTOPped) just as the safe stop begins. It used
  // to give up inside the stall: 0 of 17 servos confirmed, every yaw Goal Velocity left non-zero (the Sync Write of
  // zeros, heard after the stall, was refused by the expired watchdogs). It must keep trying, within
  // kSafeStopBudgetS, until every servo confirmed torque off and every yaw servo Goal Velocity 0.
  StartedRobot robot(0.05);
  std::thread stall = robot.stall(0.5);
  const SafeStopReport rep = robot.joints->safe_stop();
  stall.join();
  EXPECT_EQ(rep.confirmed, kAllIds);
  EXPECT_TRUE(rep.unconfirmed.empty());
  EXPECT_EQ(rep.velocity_confirmed, kYawIds);
  EXPECT_TRUE(rep.velocity_unconfirmed.empty());
  EXPECT_TRUE(rep.reasons.empty()) << rep.reasons.front().second;
  EXPECT_EQ(rep.watchdog_expired, kAllIds);  // the stall did expire them (else this test shows nothing)
  EXPECT_EQ(rep.watchdog_cleared, kYawIds);  // and so every yaw goal had to be zeroed again after torque off
  EXPECT_GE(rep.seconds, 0.45);              // it did outlast the stall ...
  EXPECT_LT(rep.seconds, JointBus::kSafeStopBudgetS + 0.5);  // ... within its bound
  EXPECT_GE(rep.rounds, 2);
  for (int id : kAllIds) {
    const dynamixel::ServoState st = robot.emu->state(id);
    EXPECT_FALSE(st.torque) << "servo " << id;
    EXPECT_EQ(st.goal_velocity, 0) << "servo " << id;
  }
}

TEST(FirmwareLoop, SafeStopNamesEveryServoItCouldNotConfirmWhenTheBudgetRunsOut) {
  // A stall that outlasts the budget (here: the whole safe stop, with a budget of 0 s, so kSafeStopAttempts rounds):
  // every servo is reported, each with the reason of its last failure; the servos' watchdogs are what remains.
  StartedRobot robot(0.005);
  std::atomic<bool> release{false};
  std::thread stall = robot.stall(0.0, &release);
  const SafeStopReport rep = robot.joints->safe_stop(0.0);
  release = true;
  stall.join();
  EXPECT_EQ(rep.rounds, JointBus::kSafeStopAttempts);
  EXPECT_TRUE(rep.confirmed.empty());
  EXPECT_EQ(rep.unconfirmed, kAllIds);
  EXPECT_EQ(rep.velocity_unconfirmed, kYawIds);
  ASSERT_EQ(rep.reasons.size(), kAllIds.size());
  for (std::size_t k = 0; k < kAllIds.size(); ++k) {
    EXPECT_EQ(rep.reasons[k].first, kAllIds[k]);
    EXPECT_NE(rep.reasons[k].second.find("Torque Enable = 0: servo " + std::to_string(kAllIds[k]) + ": timeout"),
              std::string::npos)
        << rep.reasons[k].second;
  }
}

TEST(FirmwareLoop, SafeStopNeverLeavesAServoTorqueOffWithAGoalVelocityItDidNotZero) {
  // Issue 16, under load with no fault injected: servos 1, 3 and 5 were left with torque 0 but Goal Velocity -3/3/3.
  // Made deterministic: every watchdog has expired (the Sync Write of zeros is refused), the broadcast torque off
  // is heard, but the first 12 replies are lost. The old stop spent its 3 attempts per servo on those and left
  // servos 1, 3 (and 2, 4) unconfirmed, so their goal was never zeroed. Each yaw servo now gets Goal Velocity = 0
  // before its torque off, and the rounds go on until every servo confirmed both.
  for (int drops : {6, 12, 30}) {
    StartedRobot robot(0.005);
    robot.emu->with_chain([](dynamixel::ServoChain& c) {
      for (std::size_t i = 0; i < c.size(); ++i) c.at(i).expire_watchdog();
      return 0;
    });
    robot.emu->inject(dynamixel::FaultKind::kDrop, drops);
    const SafeStopReport rep = robot.joints->safe_stop();
    EXPECT_EQ(rep.confirmed, kAllIds) << drops << " drops";
    EXPECT_EQ(rep.velocity_confirmed, kYawIds) << drops << " drops";
    EXPECT_TRUE(rep.reasons.empty()) << drops << " drops";
    for (int id : kAllIds) {
      const dynamixel::ServoState st = robot.emu->state(id);
      EXPECT_FALSE(st.torque) << "servo " << id << ", " << drops << " drops";
      EXPECT_EQ(st.goal_velocity, 0) << "servo " << id << ", " << drops << " drops";
    }
  }
}

namespace {

/// The virtual clock that, at each wait of cycle k, takes the pitch servos' Goal Position: what cycle k-1 wrote.
/// A restart of the clock (the homing move's, then the experiment's t = 0) starts the record again.
class GoalRecordingClock final : public LoopClock {
 public:
  GoalRecordingClock(double dt, dynamixel::Emulator& emu, const JointMap& map, int n)
      : LoopClock(dt), inner_(dt, emu), emu_(emu), map_(map), n_(n) {}
  void resume(double t) override {
    goals.clear();
    inner_.resume(t);
  }
  double wait(int k, const volatile std::sig_atomic_t* stop) override {
    const double late = inner_.wait(k, stop);
    if (k > 0) {
      std::vector<std::int32_t> g;
      for (int i = 0; i + 1 < n_; ++i) g.push_back(emu_.state(map_.ids()[JointMap::pitch_index(i)]).goal_position);
      goals.push_back(g);
    }
    return late;
  }
  double now() const override { return inner_.now(); }
  bool realtime() const override { return false; }
  std::vector<std::vector<std::int32_t>> goals;  ///< goals[k]: the pitch goals cycle k wrote

 private:
  VirtualClock inner_;
  dynamixel::Emulator& emu_;
  const JointMap& map_;
  int n_;
};

/// The `grounded` column of `dir`/log.csv, one mask per row.
std::vector<Grounded> logged_modes(const std::string& dir) {
  std::ifstream in(dir + "/log.csv");
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  std::size_t col = 0;
  while (col < header.size() && header[col] != "grounded") ++col;
  std::vector<Grounded> out;
  while (std::getline(in, line)) {
    const std::string g = split(line).at(col);
    Grounded m;
    for (std::size_t i = 0; i < g.size(); ++i) m.set(i, g[i] == '1');
    out.push_back(m);
  }
  return out;
}

/// The pitch goals (raw) of the lift pattern that lifts every wheel not in `down`.
std::vector<std::int32_t> pattern_goals(const JointMap& map, int n, const Grounded& down, double lift_angle) {
  VectorN<double> pitch;
  lift_pattern(n, down, lift_angle, pitch);
  std::vector<std::int32_t> g;
  for (int i = 0; i + 1 < n; ++i) g.push_back(map.position_raw(JointMap::pitch_index(i), pitch(i)));
  return g;
}

struct GoalRun {
  LoopResult result;
  std::vector<Grounded> modes;                   ///< the mode of each step (log.csv)
  std::vector<std::vector<std::int32_t>> goals;  ///< the pitch goals each step wrote to the bus
};

GoalRun run_recording_goals(const std::string& name, const std::string& text) {
  GoalRun run;
  const std::string dir = ::testing::TempDir() + "fw_" + name;
  std::filesystem::create_directories(dir);
  const config::Config cfg = config::parse(text);
  BusConfig bus_cfg = cfg.bus;
  bus_cfg.latency_allowance = bus_cfg.emulator_latency_allowance;
  const JointMap map(cfg.robot.n, bus_cfg);
  dynamixel::EmulatorOptions eo = emulator_options(bus_cfg, true);
  dynamixel::Emulator emu(eo);
  place_start_shape(emu, map, cfg.initial.phi, eo.ids);
  dynamixel::Bus bus;
  bus.open(emu.port_path(), bus_options(bus_cfg));
  JointBus joints(bus, map, bus_cfg);
  SimulatedPoseSource source(cfg, cfg.mocap);
  GoalRecordingClock clock(cfg.control.dt, emu, map, cfg.robot.n);
  FirmwareLoop fw(cfg, bus_cfg, cfg.mocap, joints, source, clock, dir);
  run.result = fw.run();
  run.goals = clock.goals;
  run.goals.emplace_back();  // the last cycle's goals, after the run (the safe stop leaves Goal Position alone)
  for (int i = 0; i + 1 < cfg.robot.n; ++i)
    run.goals.back().push_back(emu.state(map.ids()[JointMap::pitch_index(i)]).goal_position);
  run.modes = logged_modes(dir);
  return run;
}

}  // namespace

// [modes] set_down at a mode switch: for set_down seconds (3 cycles of 0.05 s here) the pitch goals on the bus are
// those that lift only what both modes lift (the wheels grounded in either stay down), then the new mode's. With
// set_down = 0 every cycle's goals are its own mode's (the old behaviour, and the check that the first part sees
// something).
TEST(FirmwareLoop, AtAModeSwitchTheWheelsOfBothModesStayDownForSetDown) {
  const std::string common = "[bus]\nlift_shape = \"pattern\"\n";
  const config::Config cfg = config::parse(paper_config(10.0, common));
  const JointMap map(cfg.robot.n, cfg.bus);
  const int n = cfg.robot.n;
  const double a = cfg.bus.lift_angle;
  for (const double set_down : {0.15, 0.0}) {
    const std::string text = paper_config(10.0, common + "[modes]\nset_down = " + std::to_string(set_down) + "\n");
    GoalRun r = run_recording_goals(set_down > 0 ? "set_down" : "set_down_0", text);
    ASSERT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
    ASSERT_EQ(r.modes.size(), 200u);
    ASSERT_EQ(r.goals.size(), 200u);
    int switches = 0, set_down_cycles = 0, differ_from_mode = 0;
    int last_switch = -1000;
    for (int k = 0; k < 200; ++k) {
      const Grounded& mode = r.modes[k];
      if (k > 0 && mode != r.modes[k - 1]) {
        ++switches;
        ASSERT_GT(k - last_switch, 3) << "switches closer than the set-down: this check takes one at a time";
        last_switch = k;
      }
      // Within 0.15 s = 3 cycles of a switch: the union of the mode before the switch and the new one.
      const bool within = set_down > 0 && last_switch >= 0 && k - last_switch < 3;
      const Grounded down = within ? (r.modes[last_switch - 1] | mode) : mode;
      set_down_cycles += within;
      differ_from_mode += r.goals[k] != pattern_goals(map, n, mode, a);
      EXPECT_EQ(r.goals[k], pattern_goals(map, n, down, a))
          << "set_down " << set_down << ", step " << k << " (last switch at step " << last_switch << ")";
    }
    std::printf("set_down = %.2f s: %d switches, %d cycles of set-down, %d cycles whose goals are not their mode's\n",
                set_down, switches, set_down_cycles, differ_from_mode);
    EXPECT_GE(switches, 2);
    if (set_down > 0) {
      EXPECT_EQ(set_down_cycles, 3 * switches);
      EXPECT_GT(differ_from_mode, 0);  // some switch lifts a wheel that the mode before grounded
    } else {
      EXPECT_EQ(differ_from_mode, 0);
    }
  }
}

TEST(FirmwareLoop, HomingMovesTheJointsToTheStartShapeFirst) {
  // The servos start straight (every yaw joint at 0, the pitch joint of wheel 1 bent); the experiment must start at
  // [initial] phi with the first mode's pitch pattern, reached at no more than homing_speed.
  const std::string text = paper_config(1.0, "[bus]\nhoming_speed = 0.5\nhoming_tolerance = 0.01\n");
  LoopRun r = run_loop("homing", text, {}, {}, nullptr, /*place_initial_shape=*/false, {}, {{4, 0.2}});
  ASSERT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
  EXPECT_TRUE(r.result.homing.done);
  const double a = kPi<double> / 6;  // the paper's phi(0) = (a, -a, -a, 0, 0, a, a, 0, 0)
  EXPECT_NEAR(r.result.homing.start_error, a, 1e-3);
  EXPECT_LE(r.result.homing.final_error, 0.01);
  // Bounded speed: a / 0.5 rad/s at least, plus the settling cycles.
  EXPECT_GE(r.result.homing.duration, a / 0.5);
  EXPECT_LT(r.result.homing.duration, 2 * a / 0.5 + 2.0);
  ASSERT_EQ(r.result.steps_done, 20);
  // The logged experiment starts at phi(0) (first row, t = 0).
  const config::Config cfg = config::parse(text);
  const int phi0 = column(r, "phi_0");
  ASSERT_GE(phi0, 0);
  EXPECT_NEAR(r.rows[0][0], 0.0, 1e-12);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r.rows[0][phi0 + i], cfg.initial.phi[i], 0.01) << "phi_" << i;
  expect_safe(r);
}

TEST(FirmwareLoop, HomingThatCannotArriveStopsSafely) {
  // A time limit far too short for the distance: exit 13 naming the joint, torque off.
  LoopRun r = run_loop("homing_timeout", paper_config(1.0, "[bus]\nhoming_speed = 0.2\nhoming_timeout = 0.5\n"), {}, {},
                       nullptr, /*place_initial_shape=*/false);
  EXPECT_EQ(r.result.cause, StopCause::kHomingFailed) << r.result.message;
  EXPECT_EQ(exit_code(r.result.cause), 13);
  EXPECT_NE(r.result.message.find("homing_tolerance"), std::string::npos) << r.result.message;
  EXPECT_NE(r.result.message.find("joint "), std::string::npos) << r.result.message;
  EXPECT_FALSE(r.result.homing.done);
  EXPECT_EQ(r.result.steps_done, 0);
  for (const auto& s : r.servos) {
    EXPECT_FALSE(s.torque) << "servo " << s.id;
    EXPECT_NEAR(s.velocity_rad_s, 0.0, 1e-12);
  }
}

TEST(FirmwareLoop, LogThroughTheRingEqualsTheInlineLog) {
  // The writer thread must write exactly what the loop formatted inline would (virtual time: identical runs).
  LoopRun a = run_loop("log_ring", paper_config(2.0));
  LoopRun b = run_loop("log_inline", paper_config(2.0, "[bus]\nlog_thread = false\n"));
  ASSERT_EQ(a.result.cause, StopCause::kFinished) << a.result.message;
  ASSERT_EQ(b.result.cause, StopCause::kFinished) << b.result.message;
  auto text = [](const std::string& dir) {
    std::ifstream in(dir + "/log.csv");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string ta = text(a.dir), tb = text(b.dir);
  EXPECT_EQ(a.rows.size(), 40u);
  EXPECT_EQ(ta, tb);
  EXPECT_GT(ta.size(), 1000u);
}

// [bus] reboot_on_error: an Overload Error on a yaw servo, then on a pitch servo. Each is rebooted, set up again,
// and the shape restored, while the experiment's clock is held; the run goes on as if nothing had happened: every
// row is there at t = k dt, and it tracks as the kinematic experiment does (the joints stood still meanwhile).
// The yaw servo's angle is past half a turn from its centre ([bus] zero_offset 3.0 rad), so its reboot takes a turn
// from its Present Position, which the recovery must give back: otherwise phi_0 would jump by 2 pi.
TEST(FirmwareLoop, RebootOnErrorRecoversFromOverloadsAndGoesOn) {
  std::string bus = "[bus]\nreboot_on_error = true\nzero_offset = [3.0";
  for (int j = 1; j < 17; ++j) bus += ", 0.0";
  bus += "]\n";
  const std::string text = paper_config(6.0, bus);
  dynamixel::FaultConfig f;
  f.overload.push_back({1, 1.5});  // yaw joint 1 (phi_0)
  f.overload.push_back({8, 3.0});  // pitch joint 8 (wheel 3)
  LoopRun r = run_loop("reboot", text, f);
  ASSERT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
  EXPECT_EQ(r.result.steps_done, 120);
  EXPECT_EQ(r.result.reboots, 2);
  EXPECT_EQ(fault_rows(r.dir, "reboot"), 2);
  EXPECT_EQ(fault_rows(r.dir, "recovered"), 2);
  EXPECT_EQ(fault_rows(r.dir, "retried"), 0) << "the boot's unanswered Pings are not the next read's faults";
  expect_safe(r);
  // The precondition of the turn: phi_0 + 3.0 rad beyond pi all along (the reboot came in the first half).
  const int phi0 = column(r, "phi_0");
  double phi0_min = 1e9;
  for (std::size_t k = 0; k < r.rows.size() / 2; ++k) phi0_min = std::min(phi0_min, r.rows[k][phi0]);
  ASSERT_GT(phi0_min + 3.0, kPi<double>) << "servo 1 never passed half a turn: the test shows nothing";
  const KinematicGap g = compare_with_kinematics(r, text);
  std::printf("two reboots, %.3f s of recovery: max |e - e_sim| = %.4g, max |phi - phi_sim| = %.4g, %d steps in "
              "other modes\n", r.result.recovery_time, g.e_gap, g.phi_gap, g.mode_steps_differ);
  EXPECT_LT(g.e_gap, 0.01);
  EXPECT_LT(g.phi_gap, 0.05);
}

// An expired Bus Watchdog mid-run is recoverable too (the servo is well; the bus was silent for it).
TEST(FirmwareLoop, RebootOnErrorRecoversAnExpiredWatchdog) {
  dynamixel::FaultConfig f;
  f.watchdog.push_back({6, 1.0});
  LoopRun r = run_loop("reboot_watchdog", paper_config(3.0, "[bus]\nreboot_on_error = true\n"), f);
  ASSERT_EQ(r.result.cause, StopCause::kFinished) << r.result.message;
  EXPECT_EQ(r.result.steps_done, 60);
  EXPECT_EQ(r.result.reboots, 1);
  expect_safe(r);
}

// What a reboot does not mend stops as before, and says why it was not rebooted: an overheated servo, and an error
// that comes back more often than [bus] max_reboots allows.
TEST(FirmwareLoop, RebootOnErrorStopsOnWhatARebootDoesNotMend) {
  {
    dynamixel::FaultConfig f;
    f.overheat.push_back({7, 1.0});
    LoopRun r = run_loop("reboot_overheat", paper_config(3.0, "[bus]\nreboot_on_error = true\n"), f);
    EXPECT_EQ(r.result.cause, StopCause::kHardwareError) << r.result.message;
    EXPECT_EQ(r.result.reboots, 0);
    EXPECT_NE(r.result.message.find("Overheating Error"), std::string::npos) << r.result.message;
    EXPECT_NE(r.result.message.find("not rebooted"), std::string::npos) << r.result.message;
    expect_safe(r);
  }
  {
    dynamixel::FaultConfig f;
    for (double t : {0.8, 1.6, 2.4}) f.overload.push_back({3, t});
    LoopRun r = run_loop("reboot_max", paper_config(4.0, "[bus]\nreboot_on_error = true\nmax_reboots = 2\n"), f);
    EXPECT_EQ(r.result.cause, StopCause::kHardwareError) << r.result.message;
    EXPECT_EQ(r.result.reboots, 2);
    EXPECT_NE(r.result.message.find("max_reboots = 2"), std::string::npos) << r.result.message;
    expect_safe(r);
  }
}

// A servo that is still silent [bus] reboot_timeout after its Reboot is lost (exit 5), and the safe stop follows.
TEST(FirmwareLoop, RebootOnErrorGivesUpOnAServoThatDoesNotComeBack) {
  dynamixel::FaultConfig f;
  f.overload.push_back({5, 1.0});
  LoopRun r = run_loop("reboot_silent", paper_config(3.0, "[bus]\nreboot_on_error = true\nreboot_timeout = 0.5\n"), f,
                       {}, nullptr, true, {}, {}, nullptr, /*reboot_time=*/5.0);
  EXPECT_EQ(r.result.cause, StopCause::kServoLost) << r.result.message;
  EXPECT_NE(r.result.message.find("reboot_timeout = 0.50"), std::string::npos) << r.result.message;
  EXPECT_EQ(fault_rows(r.dir, "recovered"), 0);
  expect_safe(r);
}

// [modes] min_lift_clearance in snake-controller: the rest clearance is that of the shape the bus commands, so the
// mode filter designs it with [bus] lift_angle and pitch_limit; the fixed pattern has no solved shape to rest.
TEST(FirmwareLoop, RestClearanceDesignsTheShapeTheBusCommands) {
  const config::Config cfg = config::parse(
      paper_config(1.0, "[modes]\nmin_lift_clearance = 0.5\n[bus]\nlift_angle = 0.06\npitch_limit = 0.4\n"));
  const LoopSpec<PlanarModeld> spec = firmware_loop_spec(cfg, cfg.bus);
  EXPECT_NEAR(spec.support.lift.lift_height, 2 * 0.0685 * std::sin(0.06), 1e-15);
  EXPECT_DOUBLE_EQ(spec.support.lift.limit, 0.4);
  EXPECT_DOUBLE_EQ(spec.support.min_lift_clearance, 0.5);
  const config::Config pattern =
      config::parse(paper_config(1.0, "[modes]\nmin_lift_clearance = 0.5\n[bus]\nlift_shape = \"pattern\"\n"));
  try {
    firmware_loop_spec(pattern, pattern.bus);
    ADD_FAILURE() << "the pattern was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("needs [bus] lift_shape = \"solved\""), std::string::npos) << e.what();
  }
  const config::Config off = config::parse(paper_config(1.0, "[bus]\nlift_shape = \"pattern\"\n"));
  EXPECT_FALSE(firmware_loop_spec(off, off.bus).support.lift_enabled());
}
