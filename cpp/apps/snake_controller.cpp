// snake-controller: the firmware-style loop of snakecpp on a Dynamixel bus (real or emulated).
//
//   snake-controller --config X.toml [--port /dev/ttyUSB0 --baud 4000000 | --emulate [--no-realtime]] --out DIR
//
// Writes DIR/log.csv (the columns of `snakecpp simulate`, flushed every cycle), DIR/faults.csv (every bus fault)
// and DIR/controller.json (cause, timing, bus counters; with --emulate also the emulated servos' final state).
// The exit status names why it stopped (docs/firmware.md, "Exit codes").
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "snakecpp/io/atomic_file.hpp"
#include "snakecpp/io/config/config.hpp"
#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/dynamixel/emulator.hpp"
#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/firmware/emulated_chain.hpp"
#include "snakecpp/firmware/firmware_loop.hpp"
#include "snakecpp/firmware/joint_bus.hpp"
#include "snakecpp/firmware/joint_map.hpp"
#include "snakecpp/firmware/loop_clock.hpp"
#include "snakecpp/mocap/simulated_pose.hpp"
#include "snakecpp/firmware/stop_cause.hpp"
#include "snakecpp/mocap/natnet_pose.hpp"
#include "snakecpp/mocap/udp_pose.hpp"

namespace {

volatile std::sig_atomic_t g_signal = 0;
void on_signal(int sig) { g_signal = sig; }

const char* kUsage =
    "usage: snake-controller --config X.toml [--port DEVICE] [--baud B] --out DIR\n"
    "       snake-controller --config X.toml --emulate [--no-realtime] [--fault SPEC]... --out DIR\n"
    "  --config X.toml   experiment config with [bus] and [mocap] sections (required)\n"
    "  --out DIR         output directory for log.csv, faults.csv, controller.json (required)\n"
    "  --port DEVICE     serial device of the servo bus (default: [bus] port)\n"
    "  --baud B          bus rate: 9600 57600 115200 1000000 2000000 3000000 4000000 4500000 (default: [bus] baud)\n"
    "  --emulate         run on an in-process emulated XH430-V350-R chain on a pseudo-terminal\n"
    "  --no-realtime     with --emulate: the emulator's virtual clock (as fast as the loop computes)\n"
    "  --fault SPEC      with --emulate: drop=P crc=P garbage=P late=P[:SECONDS] vanish=ID@SECONDS\n"
    "                    overload=ID@SECONDS overheat=ID@SECONDS watchdog=ID@SECONDS seed=N (repeatable)\n"
    "  --model ID=NUM    with --emulate: emulated servo ID reports model number NUM (repeatable)\n"
    "  --position ID=RAD with --emulate: emulated servo ID starts at servo angle RAD instead of the [initial]\n"
    "                    shape (repeatable)\n"
    "  --no-homing       skip the homing move to the start shape ([bus] homing = false)\n"
    "  --reboot-on-error reboot a servo whose error a reboot clears (overload, input voltage, an expired Bus\n"
    "                    Watchdog), restore the shape and go on, at most [bus] max_reboots times\n"
    "                    ([bus] reboot_on_error = true)\n"
    "  --quiet           no progress line\n"
    "Exit status: 0 finished, 2 usage/config, 3 start refused, 4 bus fault, 5 servo lost, 6 hardware error,\n"
    "7 missed deadlines, 8 stale pose, 9 joint limit, 10 bad command, 11 log error, 12 wrong servo model,\n"
    "13 homing failed, 14 pose source, 15 watchdog expired, 130 SIGINT, 143 SIGTERM.\n";

/// What the real-time set-up achieved (controller.json "realtime_setup").
struct RealtimeSetup {
  int fifo_priority = 0;       ///< SCHED_FIFO priority in force (0: normal scheduling)
  bool memory_locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  bool timer_slack_set = false;///< PR_SET_TIMERSLACK 1 ns succeeded
};

/// Prepares the process for the real-time loop: 1 ns timer slack (the kernel otherwise delays a normal thread's
/// wake-ups by up to 50 us), every page locked in RAM and 512 KiB of stack touched (no page fault in the loop),
/// and SCHED_FIFO at `priority` (> 0) if allowed. Refusals are warnings: the loop still runs.
RealtimeSetup prepare_realtime(int priority, bool lock_memory) {
  RealtimeSetup r;
  r.timer_slack_set = ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0;
  if (lock_memory) {
    // MCL_FUTURE only without a locked-memory limit: under a limit, later thread stacks would fail to map.
    rlimit lim{};
    const bool unlimited = ::getrlimit(RLIMIT_MEMLOCK, &lim) == 0 && lim.rlim_cur == RLIM_INFINITY;
    r.memory_locked = ::mlockall(unlimited ? (MCL_CURRENT | MCL_FUTURE) : MCL_CURRENT) == 0;
    if (!r.memory_locked)
      std::cerr << "snake-controller: warning: mlockall failed (" << std::strerror(errno)
                << "); page faults may delay cycles ([bus] lock_memory = false silences this)\n";
    volatile char stack[512 * 1024];
    for (std::size_t i = 0; i < sizeof stack; i += 4096) stack[i] = 0;
  }
  if (priority > 0) {
    sched_param p{};
    p.sched_priority = priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &p) == 0) r.fifo_priority = priority;
    else
      std::cerr << "snake-controller: warning: SCHED_FIFO priority " << priority << " refused (" << std::strerror(errno)
                << "); running with normal scheduling (run as a user with CAP_SYS_NICE, or under chrt)\n";
  } else {
    const int pol = ::sched_getscheduler(0);
    if (pol == SCHED_FIFO || pol == SCHED_RR) {
      sched_param p{};
      ::sched_getparam(0, &p);
      r.fifo_priority = p.sched_priority;  // inherited, e.g. from chrt
    }
  }
  return r;
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "snake-controller: error: " << msg << "\n" << kUsage;
  std::exit(snakecpp::firmware::exit_code(snakecpp::firmware::StopCause::kUsage));
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
    else o += c;
  }
  return o;
}

void write_timing(std::FILE* f, const char* name, const snakecpp::firmware::TimingSummary& t, bool comma = true) {
  std::fprintf(f, "  \"%s_us\": {\"mean\": %.3f, \"p50\": %.3f, \"p99\": %.3f, \"p999\": %.3f, \"max\": %.3f}%s\n",
               name, 1e6 * t.mean, 1e6 * t.p50, 1e6 * t.p99, 1e6 * t.p999, 1e6 * t.max, comma ? "," : "");
}

void write_ids(std::FILE* f, const std::vector<int>& v) {
  std::fputc('[', f);
  for (std::size_t i = 0; i < v.size(); ++i) std::fprintf(f, "%s%d", i ? ", " : "", v[i]);
  std::fputc(']', f);
}

bool summary_not_written(const snakecpp::io::AtomicFile& file) {
  std::cerr << "snake-controller: " << file.error() << " (nothing left there; the summary is on stderr only)\n";
  return false;
}

/// Writes controller.json (atomically: io/atomic_file.hpp). Returns whether it was written; if not, says why on
/// stderr.
bool write_result(const std::string& path, const snakecpp::firmware::LoopResult& r, const std::string& config,
                  const std::string& port, int baud, bool emulate, const snakecpp::dynamixel::Emulator* emu,
                  const std::string& source_name, const std::string& source_stats,
                  const RealtimeSetup& rt) {
  using namespace snakecpp::firmware;
  snakecpp::io::AtomicFile file(path);
  std::FILE* f = file.get();
  if (!f) return summary_not_written(file);
  std::fprintf(f, "{\n  \"cause\": \"%s\",\n  \"exit_code\": %d,\n  \"message\": \"%s\",\n", stop_cause_name(r.cause),
               exit_code(r.cause), json_escape(r.message).c_str());
  std::fprintf(f, "  \"config\": \"%s\",\n  \"port\": \"%s\",\n  \"baud\": %d,\n  \"emulated\": %s,\n",
               json_escape(config).c_str(), json_escape(port).c_str(), baud, emulate ? "true" : "false");
  std::fprintf(f, "  \"realtime\": %s,\n  \"dt\": %.6f,\n  \"steps_planned\": %d,\n  \"steps_done\": %d,\n",
               r.realtime ? "true" : "false", r.dt, r.steps_planned, r.steps_done);
  std::fprintf(f, "  \"missed_deadlines\": %d,\n  \"max_consecutive_missed\": %d,\n  \"faults\": %d,\n", r.missed,
               r.max_consecutive_missed, r.faults);
  std::fprintf(f, "  \"reboots\": %d,\n  \"recovery_seconds\": %.4f,\n", r.reboots, r.recovery_time);
  write_timing(f, "lateness", r.lateness);
  write_timing(f, "cycle", r.cycle);
  write_timing(f, "pose", r.pose);
  write_timing(f, "compute", r.compute);
  write_timing(f, "bus", r.bus);
  write_timing(f, "log", r.log);
  std::fprintf(f, "  \"realtime_setup\": {\"fifo_priority\": %d, \"memory_locked\": %s, \"timer_slack_set\": %s},\n",
               rt.fifo_priority, rt.memory_locked ? "true" : "false", rt.timer_slack_set ? "true" : "false");
  std::fprintf(f, "  \"bytes_written_per_cycle\": %.3f,\n  \"bytes_read_per_cycle\": %.3f,\n",
               r.bytes_written_per_cycle, r.bytes_read_per_cycle);
  const auto& s = r.bus_stats;
  std::fprintf(f,
               "  \"bus_stats\": {\"transactions\": %zu, \"retries\": %zu, \"timeouts\": %zu, \"corrupt\": %zu, "
               "\"servo_errors\": %zu, \"stale\": %zu, \"port_errors\": %zu},\n",
               s.transactions, s.retries, s.timeouts, s.corrupt, s.servo_errors, s.stale, s.port_errors);
  std::fprintf(f, "  \"fast_read\": %s,\n  \"fallbacks\": %zu,\n", r.fast_read ? "true" : "false", r.fallbacks);
  std::fprintf(f, "  \"safe_stop\": {\"zero_sent\": %s, \"broadcast_sent\": %s",
               r.safe_stop.zero_sent ? "true" : "false", r.safe_stop.broadcast_sent ? "true" : "false");
  // Servos whose torque-off was confirmed or not; yaw servos whose Goal Velocity read back 0 after the stop, those it
  // could not be confirmed for, and those whose expired Bus Watchdog had made their goal read-only (cleared once
  // torque was off; JointBus::safe_stop).
  const std::pair<const char*, const std::vector<int>*> id_lists[] = {
      {"confirmed", &r.safe_stop.confirmed},
      {"unconfirmed", &r.safe_stop.unconfirmed},
      {"velocity_confirmed", &r.safe_stop.velocity_confirmed},
      {"velocity_unconfirmed", &r.safe_stop.velocity_unconfirmed},
      {"watchdog_cleared", &r.safe_stop.watchdog_cleared},
      {"watchdog_expired", &r.safe_stop.watchdog_expired}};
  for (const auto& [key, ids] : id_lists) {
    std::fprintf(f, ", \"%s\": ", key);
    write_ids(f, *ids);
  }
  // Why each servo in unconfirmed / velocity_unconfirmed is there (the last failure), and how long the stop tried.
  std::fprintf(f, ", \"reasons\": [");
  for (std::size_t i = 0; i < r.safe_stop.reasons.size(); ++i)
    std::fprintf(f, "%s{\"id\": %d, \"why\": \"%s\"}", i ? ", " : "", r.safe_stop.reasons[i].first,
                 json_escape(r.safe_stop.reasons[i].second).c_str());
  std::fprintf(f, "], \"rounds\": %d, \"seconds\": %.4f},\n", r.safe_stop.rounds, r.safe_stop.seconds);
  std::fprintf(f,
               "  \"homing\": {\"enabled\": %s, \"done\": %s, \"steps\": %d, \"duration\": %.4f, \"start_error\": %.6f, "
               "\"final_error\": %.6f, \"timeout\": %.3f},\n",
               r.homing.enabled ? "true" : "false", r.homing.done ? "true" : "false", r.homing.steps, r.homing.duration,
               r.homing.start_error, r.homing.final_error, r.homing.timeout);
  const auto& sel = r.selection;
  std::fprintf(f,
               "  \"selection\": {\"timing\": \"%s\", \"jobs\": %ld, \"max_wall\": %.6f, \"mean_wall\": %.6f, "
               "\"max_cpu\": %.6f, \"mean_cpu\": %.6f, \"skipped\": %ld, \"late\": %ld, \"max_late_steps\": %d},\n",
               sel.in_thread ? "thread" : "in_cycle", sel.thread.jobs, sel.thread.max_wall,
               sel.thread.jobs ? sel.thread.total_wall / static_cast<double>(sel.thread.jobs) : 0.0, sel.thread.max_cpu,
               sel.thread.jobs ? sel.thread.total_cpu / static_cast<double>(sel.thread.jobs) : 0.0, sel.timing.skipped,
               sel.timing.late, sel.timing.max_late_steps);
  std::fprintf(f, "  \"pose_source\": {\"name\": \"%s\"", json_escape(source_name).c_str());
  std::fprintf(f, "%s},\n", source_stats.c_str());
  std::fprintf(f, "  \"wall_time\": %.4f", r.wall_time);
  if (emu) {
    std::fprintf(f, ",\n  \"emulator\": {\"time\": %.4f, \"servos\": [\n", emu->time());
    const auto states = emu->states();
    for (std::size_t i = 0; i < states.size(); ++i) {
      const auto& st = states[i];
      std::fprintf(f,
                   "    {\"id\": %d, \"present\": %s, \"torque\": %s, \"mode\": %d, \"hardware_error\": %d, "
                   "\"watchdog_error\": %s, \"position_rad\": %.6f, \"velocity_rad_s\": %.6f, \"goal_velocity\": %d, "
                   "\"goal_position\": %d, \"model_number\": %d, \"torque_enables\": %zu}%s\n",
                   st.id, st.present ? "true" : "false", st.torque ? "true" : "false", st.mode, st.hardware_error,
                   st.watchdog_error ? "true" : "false", st.position_rad, st.velocity_rad_s, st.goal_velocity,
                   st.goal_position, st.model_number, st.torque_enables, i + 1 < states.size() ? "," : "");
    }
    const auto es = emu->stats();
    std::fprintf(f,
                 "  ], \"stats\": {\"bytes_in\": %zu, \"bytes_out\": %zu, \"packets_in\": %zu, \"replies\": %zu, "
                 "\"dropped\": %zu, \"corrupted\": %zu, \"garbage\": %zu, \"late\": %zu}}",
                 es.bytes_in, es.bytes_out, es.packets_in, es.replies, es.dropped, es.corrupted, es.garbage, es.late);
  }
  std::fprintf(f, "\n}\n");
  return file.commit() || summary_not_written(file);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace snakecpp;
  using namespace snakecpp::firmware;
  using namespace snakecpp::mocap;
  std::string config_path, out_dir, port;
  int baud = 0;
  bool emulate = false, no_realtime = false, quiet = false, no_homing = false, reboot_on_error = false;
  dynamixel::FaultConfig faults;
  bool have_faults = false;
  std::vector<std::pair<int, int>> models;         // --model
  std::vector<std::pair<int, double>> positions;   // --position
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc || std::string(argv[i + 1]).rfind("--", 0) == 0) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--config") config_path = value();
    else if (a == "--out") out_dir = value();
    else if (a == "--port") port = value();
    else if (a == "--baud") {
      const std::string v = value();
      char* end = nullptr;
      const long b = std::strtol(v.c_str(), &end, 10);
      if (*end || dynamixel::xh430::baud_index(static_cast<int>(b)) < 0)
        usage_error("--baud " + v +
                    " is not an XH430 rate: need one of 9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, "
                    "4500000");
      baud = static_cast<int>(b);
    } else if (a == "--emulate") emulate = true;
    else if (a == "--no-realtime") no_realtime = true;
    else if (a == "--quiet") quiet = true;
    else if (a == "--no-homing") no_homing = true;
    else if (a == "--reboot-on-error") reboot_on_error = true;
    else if (a == "--fault") {
      const std::string v = value();
      try {
        dynamixel::parse_fault(v, faults);
      } catch (const std::invalid_argument& e) {
        usage_error(std::string("--fault: ") + e.what());
      }
      have_faults = true;
    } else if (a == "--model") {
      const std::string v = value();
      try {
        models.push_back(dynamixel::parse_model(v));
      } catch (const std::invalid_argument& e) {
        usage_error(e.what());
      }
    } else if (a == "--position") {
      const std::string v = value();
      const auto eq = v.find('=');
      char* end = nullptr;
      const double rad = eq == std::string::npos ? 0.0 : std::strtod(v.c_str() + eq + 1, &end);
      char* id_end = nullptr;
      const long id = std::strtol(v.c_str(), &id_end, 10);
      if (eq == std::string::npos || *end || id_end != v.c_str() + eq || id < 0 || id > dynamixel::kMaxId ||
          !(std::abs(rad) <= 3.2))
        usage_error("--position " + v + ": need ID=RAD with ID 0..252 and |RAD| <= 3.2");
      positions.emplace_back(static_cast<int>(id), rad);
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else {
      usage_error("unknown argument '" + a + "'");
    }
  }
  if (config_path.empty()) usage_error("--config is required");
  if (out_dir.empty()) usage_error("--out is required");
  if (emulate && !port.empty()) usage_error("--port and --emulate exclude each other: use one");
  if (no_realtime && !emulate) usage_error("--no-realtime needs --emulate (a real bus runs in real time)");
  if (have_faults && !emulate) usage_error("--fault needs --emulate (faults are injected by the emulator)");
  if (!models.empty() && !emulate) usage_error("--model needs --emulate (it sets an emulated servo's model number)");
  if (!positions.empty() && !emulate) usage_error("--position needs --emulate (it places an emulated servo)");

  config::Config cfg;
  BusConfig bus_cfg;
  mocap::MocapConfig mocap;
  try {
    if (!std::filesystem::exists(config_path)) throw std::invalid_argument("--config: file not found: " + config_path);
    cfg = config::load_file(config_path);
    if (cfg.is_spatial())
      throw std::invalid_argument("--config: " + config_path + " is a 3D ([spatial]) config; snake-controller runs the "
                                  "planar robot");
    if (cfg.mocap.latency > 0)
      throw std::invalid_argument("[mocap] latency is a simulated engine's perturbation; snake-controller measures the "
                                  "real latency of its pose source");
    // The mode selection runs in a thread of its own unless the config says otherwise: the predictive selection
    // takes many bus periods, and a cycle must never wait for it (control/selection_thread.hpp).
    if (!cfg.control.selection_given) cfg.control.selection = SelectionTiming::thread;
    bus_cfg = cfg.bus;
    check_bus_timing(bus_cfg, cfg.control.dt);  // the defaults too: this run has a bus
    mocap = cfg.mocap;
  } catch (const std::invalid_argument& e) {
    std::cerr << "snake-controller: error: " << e.what() << "\n";
    return exit_code(StopCause::kUsage);
  }
  if (baud) bus_cfg.baud = baud;
  if (no_homing) bus_cfg.homing = false;
  if (reboot_on_error) bus_cfg.reboot_on_error = true;
  if (!port.empty()) bus_cfg.port = port;
  if (emulate) bus_cfg.latency_allowance = bus_cfg.emulator_latency_allowance;
  if ((mocap.source == "udp" || mocap.source == "natnet") && no_realtime)
    usage_error("[mocap] source = \"" + mocap.source + "\" needs real time: --no-realtime runs on the emulator's "
                "virtual clock, a pose stream on the wall clock");
  try {
    std::filesystem::create_directories(out_dir);
  } catch (const std::exception& e) {
    std::cerr << "snake-controller: error: --out " << out_dir << ": " << e.what() << "\n";
    return exit_code(StopCause::kUsage);
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the sleep returns EINTR at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  RealtimeSetup rt;
  // Before any thread is created (they inherit the scheduling policy). In virtual time only when a priority is
  // asked for (bench/bench_loop.py --fifo: compute timings without preemption).
  if (!no_realtime || bus_cfg.realtime_priority > 0) rt = prepare_realtime(bus_cfg.realtime_priority, bus_cfg.lock_memory);
  const JointMap map(cfg.robot.n, bus_cfg);
  std::unique_ptr<dynamixel::Emulator> emu;
  std::string device = bus_cfg.port;
  LoopResult res;
  std::string source_name = mocap.source;
  std::string source_stats;  // the pose source's counters for controller.json (", \"key\": value" pairs)
  try {
    if (emulate) {
      dynamixel::EmulatorOptions eo = emulator_options(bus_cfg, no_realtime);
      eo.faults = faults;
      eo.models = models;
      try {
        emu = std::make_unique<dynamixel::Emulator>(eo);
      } catch (const std::invalid_argument& e) {
        usage_error(std::string("--emulate: ") + e.what());
      }
      place_start_shape(*emu, map, cfg.initial.phi, eo.ids);  // the robot starts in the [initial] shape
      for (const auto& p : positions) {
        if (map.slot_of(p.first) < 0)
          usage_error("--position " + std::to_string(p.first) + "=...: no servo with this ID in [bus] ids");
        emu->set_position(p.first, p.second);
      }
      device = emu->port_path();
    }
    dynamixel::Bus bus;
    try {
      bus.open(device, bus_options(bus_cfg));
    } catch (const std::exception& e) {
      std::cerr << "snake-controller: error: cannot open the bus on " << device << " at " << bus_cfg.baud
                << " bit/s: " << e.what() << "\n";
      return exit_code(StopCause::kStartRefused);
    }
    if (!emulate) {
      const int lt = bus.port().latency_timer_ms();
      if (lt > 1)
        std::cerr << "snake-controller: warning: the USB adapter's latency timer is " << lt
                  << " ms; set it to 1 ms for a fast loop (docs/firmware.md, \"USB latency timer\")\n";
    }
    JointBus joints(bus, map, bus_cfg);
    std::unique_ptr<HeadPoseSource> source;
    UdpPoseSource* udp = nullptr;
    NatNetPoseSource* natnet = nullptr;
    if (mocap.source == "udp" || mocap.source == "natnet") {
      try {
        if (mocap.source == "udp") {
          auto u = std::make_unique<UdpPoseSource>(mocap);
          udp = u.get();
          source = std::move(u);
        } else {
          const double head_body[3] = {cfg.calibration.head_body[0], cfg.calibration.head_body[1],
                                       cfg.calibration.head_body[2]};
          auto n = std::make_unique<NatNetPoseSource>(mocap, head_body);
          natnet = n.get();
          source = std::move(n);
        }
      } catch (const std::runtime_error& e) {
        std::cerr << "snake-controller: error: " << e.what() << "\n";
        return exit_code(StopCause::kPoseSource);
      }
    } else {
      source = std::make_unique<SimulatedPoseSource>(cfg, mocap);
    }
    source_name = source->name();
    std::unique_ptr<LoopClock> clock;
    if (emulate && no_realtime) clock = std::make_unique<VirtualClock>(cfg.control.dt, *emu);
    else clock = std::make_unique<RealTimeClock>(cfg.control.dt, bus_cfg.spin);
    const bool progress = !quiet && ::isatty(STDERR_FILENO);
    std::cerr << "snake-controller: " << cfg.steps() << " steps at " << 1.0 / cfg.control.dt << " Hz on " << device
              << " (" << bus_cfg.baud << " bit/s, " << (emulate ? (no_realtime ? "emulated, virtual time" : "emulated, real time") : "real bus")
              << "), " << map.joints() << " servos\n";
    FirmwareLoop fw(cfg, bus_cfg, mocap, joints, *source, *clock, out_dir, progress);
    res = fw.run(&g_signal);
    char buf[600];
    if (udp) {
      const UdpPoseStats u = udp->stats();
      std::snprintf(buf, sizeof buf,
                    ", \"received\": %zu, \"accepted\": %zu, \"malformed\": %zu, \"out_of_order\": %zu, "
                    "\"jumps\": %zu, \"reanchored\": %zu, \"last_frame\": %u",
                    u.received, u.accepted, u.malformed, u.out_of_order, u.jumps, u.reanchored, u.last_frame);
      source_stats = buf;
    }
    if (natnet) {
      natnet::ClientSnapshot n;
      natnet->client().snapshot(n);
      const natnet::ServerInfo& info = natnet->client().server_info();
      std::snprintf(buf, sizeof buf,
                    ", \"server\": \"%s\", \"natnet_version\": \"%d.%d\", \"head_id\": %d, \"tail_id\": %d, "
                    "\"received\": %zu, \"accepted\": %zu, \"malformed\": %zu, \"out_of_order\": %zu, "
                    "\"jumps\": %zu, \"reanchored\": %zu, \"untracked\": %zu, \"gaps\": %zu, \"last_frame\": %d",
                    json_escape(info.application).c_str(), info.natnet.major, info.natnet.minor,
                    natnet->client().body_id(0), natnet->client().body_id(1), n.received, n.accepted, n.malformed,
                    n.out_of_order, n.jumps, n.reanchored, n.untracked, n.gaps, n.frame);
      source_stats = buf;
    }
    if (emu) {
      // Let the watchdog time pass so that a servo the safe stop could not reach is seen stopped by it.
      const double wait = bus_cfg.watchdog + 0.05;
      if (no_realtime) emu->advance(wait);
      else std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
  } catch (const std::exception& e) {
    res.cause = StopCause::kInternal;
    res.message = std::string("internal error: ") + e.what();
  }
  const bool summary_written = write_result(out_dir + "/controller.json", res, config_path, device, bus_cfg.baud,
                                            emulate, emu.get(), source_name, source_stats, rt);
  if (emu) emu->stop();
  if (!summary_written) {
    // controller.json is absent: what it would have said about the servos goes to stderr with the last line.
    const SafeStopReport& ss = res.safe_stop;
    std::cerr << "snake-controller: safe stop: torque off confirmed by " << ss.confirmed.size() << " of "
              << ss.confirmed.size() + ss.unconfirmed.size() << " servos, Goal Velocity 0 by "
              << ss.velocity_confirmed.size() << " of " << ss.velocity_confirmed.size() + ss.velocity_unconfirmed.size()
              << " yaw servos";
    for (const auto& [id, why] : ss.reasons) std::cerr << "; servo " << id << ": " << why;
    std::cerr << "\n";
  }
  std::cerr << "snake-controller: " << (res.cause == StopCause::kFinished ? "finished" : "stopped") << " ("
            << stop_cause_name(res.cause) << ", exit " << exit_code(res.cause) << "): " << res.message << "; "
            << res.steps_done << "/" << res.steps_planned << " steps, " << res.missed << " missed deadlines, "
            << res.faults << " faults logged\n";
  return exit_code(res.cause);
}
