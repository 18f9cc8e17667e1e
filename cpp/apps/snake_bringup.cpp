// snake-bringup: the bring-up of a new robot's servo bus (issue 15): find the servos, give them IDs and a rate, check
// each joint's sense and zero by hand, jog one joint, record a calibration take.
//
//   snake-bringup scan --port DEV [--baud B]... [--first ID --last ID] [--json]
//   snake-bringup set-id --port DEV --baud B --id OLD --new-id NEW
//   snake-bringup set-baud --port DEV --baud B --id ID --new-baud NB
//   snake-bringup watch --config X.toml [--port DEV] [--baud B] [--rate HZ] [--count N] [--write-offsets]
//   snake-bringup jog --config X.toml [--port DEV] [--baud B] --joint J --speed RAD_S [--duration S]
//   snake-bringup record --config X.toml --out DIR --duration S [--joint-rate HZ] [--port DEV] [--baud B]
//
// The logic is in cpp/include/snakecpp/bringup/; the exit statuses are BringupExit's (docs/cli.md).
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "snakecpp/bringup/bringup_error.hpp"
#include "snakecpp/bringup/bus_identity.hpp"
#include "snakecpp/bringup/config_offsets.hpp"
#include "snakecpp/bringup/joint_jog.hpp"
#include "snakecpp/bringup/joint_watch.hpp"
#include "snakecpp/bringup/servo_scan.hpp"
#include "snakecpp/bringup/take_recorder.hpp"
#include "snakecpp/bringup/terminal_keys.hpp"
#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/firmware/joint_bus.hpp"
#include "snakecpp/io/config/config.hpp"

namespace {

using namespace snakecpp;
using bringup::BringupError;
using bringup::BringupExit;

volatile std::sig_atomic_t g_signal = 0;
void on_signal(int sig) { g_signal = sig; }

const char* kUsage =
    "usage: snake-bringup scan --port DEV [--baud B]... [--first ID --last ID] [--json]\n"
    "       snake-bringup set-id --port DEV --baud B --id OLD --new-id NEW\n"
    "       snake-bringup set-baud --port DEV --baud B --id ID --new-baud NB\n"
    "       snake-bringup watch --config X.toml [--port DEV] [--baud B] [--rate HZ] [--count N] [--write-offsets]\n"
    "       snake-bringup jog --config X.toml [--port DEV] [--baud B] --joint J --speed RAD_S [--duration S]\n"
    "       snake-bringup record --config X.toml --out DIR --duration S [--joint-rate HZ] [--port DEV] [--baud B]\n"
    "  --port DEV        serial device (watch, jog, record: default [bus] port)\n"
    "  --baud B          9600 57600 115200 1000000 2000000 3000000 4000000 4500000 (scan: repeatable, default all;\n"
    "                    watch, jog, record: default [bus] baud)\n"
    "  --first/--last    scan: Ping each ID of this range (0..252) instead of one broadcast Ping per rate\n"
    "  --json            scan: one JSON document on stdout instead of one line per servo\n"
    "  --id, --new-id    servo IDs 0..252; set-id refuses a NEW that already answers\n"
    "  --new-baud NB     set-baud: the new rate; refused if a servo with this ID already answers at NB\n"
    "  --latency-allowance S  added to every reply timeout [s], 0..1 (default 0.02; watch, jog, record: [bus] latency_allowance)\n"
    "  --config X.toml   watch, jog, record: the robot's config ([bus] ids, direction, zero_offset, limits; record:\n"
    "                    [mocap] server, ports, head_body, tail_body)\n"
    "  --rate HZ         watch: lines per second, 0 < HZ <= 100 (default 5)\n"
    "  --count N         watch: stop after N lines (default 0: until q, Enter, SIGINT)\n"
    "  --write-offsets   watch: at the end, ask to confirm the robot lies straight, then write [bus] zero_offset\n"
    "  --joint J         jog: joint 1..2n-1 (1 = phi_0 at the head, even joints pitch)\n"
    "  --speed RAD_S     jog: joint speed, signed, 0 < |RAD_S| <= [bus] velocity_limit and the model's no-load speed\n"
    "  --duration S      jog: stop after S seconds, 0 < S <= 600 (default 5); space or q stops at once;\n"
    "                    record: required, 0 < S <= 3600; q or Enter ends it early\n"
    "  --out DIR         record: writes DIR/take.csv (Motive CSV) and DIR/joints.csv (never overwritten)\n"
    "  --joint-rate HZ   record: Sync Reads of the joints per second, 1 <= HZ <= 200 (default 50)\n"
    "Exit status: 0 done; 2 usage or config; 3 refused (nothing written); 4 bus fault; 5 scan found no servo;\n"
    "6 record: the NatNet stream did not start;\n"
    "130 SIGINT, 143 SIGTERM.\n";

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "snake-bringup: error: " << msg << "\n" << kUsage;
  std::exit(bringup::exit_status(BringupExit::kUsage));
}

/// The parsed command line.
struct Args {
  std::string command, port, config;
  std::vector<int> bauds;
  int first = -1, last = -1, id = -1, new_id = -1, new_baud = 0, count = 0, joint = 0;
  double latency = -1, rate = 5, speed = NAN, duration = 5, joint_rate = 50;
  std::string out;
  bool json = false, write_offsets = false;
  std::set<std::string> given;
};

long parse_int(const std::string& flag, const std::string& v, long lo, long hi) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end || x < lo || x > hi)
    usage_error(flag + " " + v + " is out of range: need an integer " + std::to_string(lo) + ".." + std::to_string(hi));
  return x;
}

double parse_number(const std::string& flag, const std::string& v, const std::string& range) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !std::isfinite(x)) usage_error(flag + " " + v + ": need a number, " + range);
  return x;
}

int parse_baud(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const long b = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end || dynamixel::xh430::baud_index(static_cast<int>(b)) < 0)
    usage_error(flag + " " + v +
                " is not an X-series rate: need 9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000 or 4500000");
  return static_cast<int>(b);
}

Args parse(int argc, char** argv) {
  Args a;
  a.command = argv[1];
  const std::map<std::string, std::set<std::string>> allowed = {
      {"scan", {"--port", "--baud", "--first", "--last", "--json", "--latency-allowance"}},
      {"set-id", {"--port", "--baud", "--id", "--new-id", "--latency-allowance"}},
      {"set-baud", {"--port", "--baud", "--id", "--new-baud", "--latency-allowance"}},
      {"watch", {"--config", "--port", "--baud", "--rate", "--count", "--write-offsets", "--latency-allowance"}},
      {"jog", {"--config", "--port", "--baud", "--joint", "--speed", "--duration", "--latency-allowance"}},
      {"record", {"--config", "--port", "--baud", "--out", "--duration", "--joint-rate", "--latency-allowance"}},
  };
  const auto flags = allowed.find(a.command);
  if (flags == allowed.end()) usage_error("unknown subcommand '" + a.command + "': need scan, set-id, set-baud, watch, jog or record");
  for (int i = 2; i < argc; ++i) {
    const std::string f = argv[i];
    if (f == "-h" || f == "--help") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (!flags->second.count(f)) usage_error("unknown argument '" + f + "' for " + a.command);
    if (f != "--baud" && a.given.count(f)) usage_error(f + " is given twice");
    if (f == "--baud" && a.command != "scan" && a.given.count(f)) usage_error(f + " is given twice");
    a.given.insert(f);
    if (f == "--json") { a.json = true; continue; }
    if (f == "--write-offsets") { a.write_offsets = true; continue; }
    // A value may be negative (--speed -0.3), so only the absence of a next word is a missing value.
    if (i + 1 >= argc) usage_error(f + " needs a value");
    const std::string v = argv[++i];
    if (f == "--port") a.port = v;
    else if (f == "--out") a.out = v;
    else if (f == "--config") a.config = v;
    else if (f == "--baud") a.bauds.push_back(parse_baud(f, v));
    else if (f == "--new-baud") a.new_baud = parse_baud(f, v);
    else if (f == "--first") a.first = static_cast<int>(parse_int(f, v, 0, dynamixel::kMaxId));
    else if (f == "--last") a.last = static_cast<int>(parse_int(f, v, 0, dynamixel::kMaxId));
    else if (f == "--id") a.id = static_cast<int>(parse_int(f, v, 0, dynamixel::kMaxId));
    else if (f == "--new-id") a.new_id = static_cast<int>(parse_int(f, v, 0, dynamixel::kMaxId));
    else if (f == "--count") a.count = static_cast<int>(parse_int(f, v, 0, 100000000));
    else if (f == "--joint") a.joint = static_cast<int>(parse_int(f, v, 1, 2 * 32 - 1));
    else if (f == "--latency-allowance") {
      a.latency = parse_number(f, v, "0 <= S <= 1");
      if (!(a.latency >= 0 && a.latency <= 1)) usage_error(f + " " + v + " is out of range: need 0 <= S <= 1");
    } else if (f == "--rate") {
      a.rate = parse_number(f, v, "0 < HZ <= 100");
      if (!(a.rate > 0 && a.rate <= 100)) usage_error(f + " " + v + " is out of range: need 0 < HZ <= 100");
    } else if (f == "--duration") {
      const double hi = a.command == "record" ? bringup::RecordLimits::kMaxDuration : 600;
      const std::string range = "0 < S <= " + std::to_string(static_cast<int>(hi));
      a.duration = parse_number(f, v, range);
      if (!(a.duration > 0 && a.duration <= hi)) usage_error(f + " " + v + " is out of range: need " + range);
    } else if (f == "--joint-rate") {
      const std::string range = std::to_string(static_cast<int>(bringup::RecordLimits::kMinJointRate)) + " <= HZ <= " +
                                std::to_string(static_cast<int>(bringup::RecordLimits::kMaxJointRate));
      a.joint_rate = parse_number(f, v, range);
      if (!(a.joint_rate >= bringup::RecordLimits::kMinJointRate && a.joint_rate <= bringup::RecordLimits::kMaxJointRate))
        usage_error(f + " " + v + " is out of range: need " + range);
    } else if (f == "--speed") {
      a.speed = parse_number(f, v, "0 < |RAD_S|");
    }
  }
  auto require = [&](const char* f) {
    if (!a.given.count(f)) usage_error(std::string(f) + " is required for " + a.command);
  };
  if (a.command == "scan" || a.command == "set-id" || a.command == "set-baud") require("--port");
  if (a.command == "set-id" || a.command == "set-baud") require("--baud"), require("--id");
  if (a.command == "set-id") require("--new-id");
  if (a.command == "set-baud") require("--new-baud");
  if (a.command == "watch" || a.command == "jog" || a.command == "record") require("--config");
  if (a.command == "record") require("--out"), require("--duration");
  if (a.command == "jog") require("--joint"), require("--speed");
  if (a.given.count("--first") != a.given.count("--last")) usage_error("--first and --last go together");
  if (a.first > a.last) usage_error("--first " + std::to_string(a.first) + " --last " + std::to_string(a.last) +
                                    ": need first <= last");
  return a;
}

/// Opens the port at `baud`. \throws BringupError (bus fault) naming the device.
void open_bus(dynamixel::Bus& bus, const std::string& port, dynamixel::BusOptions o) {
  try {
    bus.open(port, o);
  } catch (const std::exception& e) {
    throw BringupError(BringupExit::kBusFault, "--port " + port + ": cannot open it at " + std::to_string(o.serial.baud) +
                                                   " bit/s: " + e.what());
  }
}

dynamixel::BusOptions plain_options(const Args& a, int baud) {
  dynamixel::BusOptions o;
  o.serial.baud = baud;
  o.serial.latency_allowance_s = a.latency >= 0 ? a.latency : 0.02;
  return o;
}

int scan(const Args& a) {
  std::vector<int> bauds = a.bauds;
  if (bauds.empty()) bauds.assign(dynamixel::xh430::kBaudRates.begin(), dynamixel::xh430::kBaudRates.end());
  dynamixel::Bus bus;
  open_bus(bus, a.port, plain_options(a, bauds.front()));
  std::vector<bringup::FoundServo> all;
  std::set<int> rates;
  for (int b : bauds) {
    bringup::ScanRange r;
    r.bauds = {b};
    r.per_id = a.first >= 0;
    if (r.per_id) r.first = a.first, r.last = a.last;
    std::cerr << "snake-bringup: scanning " << b << " bit/s ...\n";
    for (const bringup::FoundServo& s : bringup::scan_servos(bus, r)) {
      all.push_back(s);
      rates.insert(s.baud);
      if (!a.json) std::cout << bringup::describe_found(s) << std::endl;
    }
    if (g_signal) return bringup::exit_status(g_signal == SIGTERM ? BringupExit::kSigterm : BringupExit::kSigint);
  }
  if (a.json) std::cout << bringup::found_json(all) << std::flush;
  std::cerr << "snake-bringup: " << all.size() << " servo(s) found at " << rates.size() << " rate(s)\n";
  if (rates.size() > 1)
    std::cerr << "snake-bringup: note: snake-controller needs every servo at [bus] baud: move them with set-baud\n";
  for (const auto& s : all)
    if (!dynamixel::find_servo_model(s.model_number))
      std::cerr << "snake-bringup: note: servo " << s.id << " at " << s.baud << " bit/s is "
                << bringup::model_description(s.model_number) << "\n";
  return bringup::exit_status(all.empty() ? BringupExit::kNothingFound : BringupExit::kDone);
}

int set_id(const Args& a) {
  dynamixel::Bus bus;
  open_bus(bus, a.port, plain_options(a, a.bauds.front()));
  const bringup::IdentityChange c = bringup::set_servo_id(bus, a.id, a.new_id);
  std::cout << "servo " << a.id << " is now servo " << c.id << " (" << bringup::model_description(c.model_number)
            << ", firmware " << c.firmware << ") at " << c.baud << " bit/s" << std::endl;
  return 0;
}

int set_baud(const Args& a) {
  dynamixel::Bus bus;
  open_bus(bus, a.port, plain_options(a, a.bauds.front()));
  const bringup::IdentityChange c = bringup::set_servo_baud(bus, a.id, a.new_baud);
  std::cout << "servo " << c.id << " (" << bringup::model_description(c.model_number) << ", firmware " << c.firmware
            << ") now answers at " << c.baud << " bit/s (was " << a.bauds.front() << ")" << std::endl;
  return 0;
}

/// The config of watch, jog and record, with --port / --baud / --latency-allowance applied. \throws config errors.
config::Config robot_config(const Args& a) {
  if (!std::filesystem::exists(a.config)) throw std::invalid_argument("--config: file not found: " + a.config);
  config::Config cfg = config::load_file(a.config);
  if (cfg.is_spatial())
    throw std::invalid_argument("--config: " + a.config + " is a 3D ([spatial]) config; snake-bringup runs the planar "
                                "robot's servo chain");
  if (!a.port.empty()) cfg.bus.port = a.port;
  if (!a.bauds.empty()) cfg.bus.baud = a.bauds.front();
  if (a.latency >= 0) cfg.bus.latency_allowance = a.latency;
  return cfg;
}

int signal_exit() {
  return bringup::exit_status(g_signal == SIGTERM ? BringupExit::kSigterm : BringupExit::kSigint);
}

int watch(const Args& a, const config::Config& cfg) {
  const firmware::JointMap map(cfg.robot.n, cfg.bus);
  dynamixel::Bus bus;
  open_bus(bus, cfg.bus.port, firmware::bus_options(cfg.bus));
  bringup::JointWatch w(bus, map, cfg.bus.fast_read);
  w.start();
  std::cerr << "snake-bringup: torque off on " << map.joints() << " servos; joint angles [rad] as snake-controller "
            << "measures them" << (::isatty(STDIN_FILENO) ? " (q or Enter: stop)" : "") << "\n";
  {
    bringup::TerminalKeys keys;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; a.count == 0 || k < a.count; ++k) {
      const dynamixel::BusStatus st = w.read();
      if (!st.ok()) throw BringupError(BringupExit::kBusFault, "watch: reading the joints failed: " + st.message());
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cout << w.line(t) << std::endl;
      if (a.count && k + 1 == a.count) break;
      std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>((k + 1) / a.rate)));
      const int key = keys.poll();
      if (key == 'q' || key == '\n' || key == '\r') break;
      if (g_signal) return signal_exit();
    }
  }
  if (g_signal) return signal_exit();
  if (!a.write_offsets) return 0;
  std::cerr << "snake-bringup: lay the robot straight (every yaw and pitch joint at 0), then type yes and Enter to "
               "write [bus] zero_offset into " << a.config << " (anything else: nothing is written): " << std::flush;
  std::string answer;
  if (!std::getline(std::cin, answer) || answer != "yes") {
    std::cerr << "snake-bringup: not confirmed; " << a.config << " is unchanged\n";
    return 0;
  }
  const dynamixel::BusStatus st = w.read();  // the robot as it lies when the user confirmed
  if (!st.ok()) throw BringupError(BringupExit::kBusFault, "watch: reading the joints failed: " + st.message());
  const std::vector<double> z = bringup::straight_zero_offsets(map, w.raw());
  bringup::write_zero_offsets(a.config, z);
  std::cout << "zero_offset = " << bringup::toml_number_list(z) << std::endl;
  std::cerr << "snake-bringup: wrote [bus] zero_offset into " << a.config << "\n";
  return 0;
}

int jog(const Args& a, const config::Config& cfg) {
  const firmware::JointMap map(cfg.robot.n, cfg.bus);
  if (a.joint > map.joints())
    usage_error("--joint " + std::to_string(a.joint) + " is out of range: need 1.." + std::to_string(map.joints()) +
                " ([robot] n = " + std::to_string(cfg.robot.n) + ")");
  dynamixel::Bus bus;
  open_bus(bus, cfg.bus.port, firmware::bus_options(cfg.bus));
  bringup::JointJog j(bus, map, cfg.bus, cfg.robot.joint_limit, a.joint - 1);
  j.identify();
  j.check_speed(a.speed);  // before anything is written
  bringup::JogStop why = bringup::JogStop::kBusFault;
  std::string failure;
  {
    bringup::TerminalKeys keys;
    std::cerr << "snake-bringup: jogging " << j.describe() << " at " << a.speed << " rad/s for at most " << a.duration
              << " s, limit +-" << j.limits().angle << " rad (" << j.limits().angle_from << ")"
              << (keys.active() ? "; space or q: stop" : "") << "\n";
    try {
      j.start(a.speed);
      double last_print = -1;
      why = j.run(a.speed, a.duration,
                  [&] {
                    const int k = keys.poll();
                    if (k == ' ' || k == 'q' || k == 'Q') return bringup::JogRequest::kKey;
                    return g_signal ? bringup::JogRequest::kSignal : bringup::JogRequest::kNone;
                  },
                  [&](double t, double angle) {
                    if (t - last_print < 0.2) return;
                    last_print = t;
                    char buf[64];
                    std::snprintf(buf, sizeof buf, "t=%.3f %s=%+.4f", t, bringup::joint_name(a.joint - 1).c_str(), angle);
                    std::cout << buf << std::endl;
                  });
      if (why == bringup::JogStop::kBusFault) failure = j.fault();
    } catch (...) {  // whatever ended the jog (a refusal, a port that failed), the stop is tried before it goes on
      const bool stopped = j.stop();
      if (!stopped) std::cerr << "snake-bringup: warning: the stop could not be confirmed\n";
      throw;
    }
  }
  const bool stopped = j.stop();
  char buf[200];
  std::snprintf(buf, sizeof buf, "stopped (%s): %s=%+.4f rad, moved %+.4f rad", bringup::jog_stop_name(why),
                bringup::joint_name(a.joint - 1).c_str(), j.angle(), j.angle() - j.start_angle());
  std::cout << buf << std::endl;
  if (!stopped)
    throw BringupError(BringupExit::kBusFault, j.describe() + ": the stop (Goal Velocity 0, torque off) could not be "
                                               "read back; the Bus Watchdog stops the servo, check it by hand");
  if (why == bringup::JogStop::kBusFault) throw BringupError(BringupExit::kBusFault, j.describe() + ": " + failure);
  if (why == bringup::JogStop::kSignal) return signal_exit();
  return 0;
}

int record(const Args& a, const config::Config& cfg) {
  namespace fs = std::filesystem;
  for (const char* f : {"take.csv", "joints.csv"})  // before the bus: a recording is never overwritten
    if (fs::exists(fs::path(a.out) / f))
      usage_error("--out " + a.out + ": " + (fs::path(a.out) / f).string() +
                  " exists; a recording is never overwritten (choose another --out or remove it)");
  const firmware::JointMap map(cfg.robot.n, cfg.bus);
  dynamixel::Bus bus;
  open_bus(bus, cfg.bus.port, firmware::bus_options(cfg.bus));
  bringup::TakeRecorder rec(bus, map, cfg.bus.fast_read, cfg.mocap);
  if (!rec.start(&g_signal)) return signal_exit();  // nothing written
  rec.open(a.out);
  bringup::RecordStop why = bringup::RecordStop::kDuration;
  {
    bringup::TerminalKeys keys;
    std::cerr << "snake-bringup: torque off on " << map.joints() << " servos; recording " << a.duration << " s of NatNet "
              << "frames (\"" << cfg.mocap.head_body << "\", \"" << cfg.mocap.tail_body << "\" from " << cfg.mocap.server
              << ") and joint readings at " << a.joint_rate << " Hz into " << a.out
              << (keys.active() ? " (q or Enter: stop)" : "") << "\n";
    long last_frames = 0;
    why = rec.run(
        a.duration, a.joint_rate,
        [&](bringup::RecordStop& w) {
          const int k = keys.poll();
          if (k == 'q' || k == 'Q' || k == '\n' || k == '\r') w = bringup::RecordStop::kKey;
          else if (g_signal) w = bringup::RecordStop::kSignal;
          else return false;
          return true;
        },
        [&](const bringup::RecordCounts& c) {
          std::cerr << "snake-bringup: " << bringup::describe_counts(c)
                    << (c.frames == last_frames ? "  (no frame in the last second)" : "") << "\n";
          last_frames = c.frames;
        });
  }
  const bringup::RecordCounts c = rec.counts();
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "snake-bringup: recorded %.1f s (%s): %s %ld frames (%.1f Hz; head untracked %ld, tail untracked %ld, "
                "dropped %ld; pose latency mean %.1f ms, max %.1f ms), %s %ld rows (%.1f Hz; failed reads %ld, late %ld)\n",
                c.elapsed, bringup::record_stop_name(why), rec.take_path().c_str(), c.frames,
                c.elapsed > 0 ? c.frames / c.elapsed : 0.0, c.head_untracked, c.tail_untracked, c.dropped,
                1e3 * c.latency_mean, 1e3 * c.latency_max, rec.joints_path().c_str(), c.joint_rows,
                c.elapsed > 0 ? c.joint_rows / c.elapsed : 0.0, c.failed_reads, c.late_reads);
  std::cerr << buf;
  if (c.unstamped > 0)
    std::cerr << "snake-bringup: warning: " << c.unstamped << " frames had no server stamps and are timed at their "
              << "arrival, late by the stream's latency\n";
  if (c.frames == 0 || c.head_untracked == c.frames || c.tail_untracked == c.frames)
    std::cerr << "snake-bringup: warning: " << (c.frames == 0 ? "no frame was recorded"
                                                : c.head_untracked == c.frames ? "the head body was never tracked"
                                                                               : "the tail body was never tracked")
              << ": snakecpp calibrate cannot use this take\n";
  std::cout << "snakecpp calibrate --config " << a.config << " --mocap " << rec.take_path() << " --joints "
            << rec.joints_path() << " --out " << (fs::path(a.out) / "calib.toml").string() << std::endl;
  if (why == bringup::RecordStop::kSignal) return signal_exit();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) usage_error("a subcommand is required: scan, set-id, set-baud, watch, jog or record");
  if (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    std::cout << kUsage;
    return 0;
  }
  const Args a = parse(argc, argv);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  try {
    if (a.command == "scan") return scan(a);
    if (a.command == "set-id") return set_id(a);
    if (a.command == "set-baud") return set_baud(a);
    config::Config cfg;
    try {
      cfg = robot_config(a);
    } catch (const std::invalid_argument& e) {
      std::cerr << "snake-bringup: error: " << e.what() << "\n";
      return bringup::exit_status(BringupExit::kUsage);
    }
    if (a.command == "watch") return watch(a, cfg);
    if (a.command == "record") return record(a, cfg);
    return jog(a, cfg);
  } catch (const BringupError& e) {
    std::cerr << "snake-bringup: error: " << e.what() << "\n";
    return bringup::exit_status(e.exit);
  } catch (const std::invalid_argument& e) {
    std::cerr << "snake-bringup: error: " << e.what() << "\n";
    return bringup::exit_status(BringupExit::kUsage);
  } catch (const std::exception& e) {
    std::cerr << "snake-bringup: internal error: " << e.what() << "\n";
    return bringup::exit_status(BringupExit::kInternal);
  }
}
