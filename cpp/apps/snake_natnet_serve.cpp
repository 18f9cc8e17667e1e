// snake-natnet-serve: a NatNet stream emulator. It replays a recorded take (a Motive CSV export or a snakecpp
// log.csv) as Motive would stream it: rigid body `head` (id 1) and `tail` (id 2), in Motive's default Y-up frame.
//
//   snake-natnet-serve --from FILE [--rate HZ] [--server 127.0.0.1] [--command-port 1510] [--data-port 1511]
//                      [--multicast] [--multicast-group 239.255.42.99] [--version 4.1] [--loop] [--height M]
//                      [--fault drop=P,reorder=P,invalid=P,latency=S] [--seed N] [--wait-client S]
//                      [--play-on-request] [--head-body NAME] [--tail-body NAME] [--up-axis y|z]
//
// The first line on stdout says it is ready, with its ports. It streams until the take ends (or forever with
// --loop) and until SIGINT/SIGTERM, then prints its counters to stderr. `snakecpp natnet-serve` runs it; see
// docs/natnet.md.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <random>
#include <string>

#include "snakecpp/firmware/loop_clock.hpp"
#include "snakecpp/mocap/motive_frame.hpp"
#include "snakecpp/natnet/recorded_take.hpp"
#include "snakecpp/natnet/stream_server.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* kUsage =
    "usage: snake-natnet-serve --from FILE [--rate HZ] [--server ADDR] [--command-port P] [--data-port P]\n"
    "                          [--multicast] [--multicast-group ADDR] [--version V] [--loop] [--height M]\n"
    "                          [--fault SPEC] [--seed N] [--wait-client S] [--play-on-request]\n"
    "                          [--head-body NAME] [--tail-body NAME] [--up-axis y|z]\n"
    "  --from FILE          a Motive CSV take (by its header) or a snakecpp log.csv (by its columns)\n"
    "  --rate HZ            frames per second, 1..1000 (default 120)\n"
    "  --server ADDR        IPv4 address to bind and stream from (default 127.0.0.1)\n"
    "  --command-port P     command port, 0..65535; 0 = any free port (default 1510)\n"
    "  --data-port P        multicast data port, 1..65535 (default 1511)\n"
    "  --multicast          stream to the multicast group instead of to each connected client\n"
    "  --multicast-group A  the group (default 239.255.42.99)\n"
    "  --version V          NatNet version of the stream: 3.0, 3.1, 4.0 or 4.1 (default 4.1)\n"
    "  --loop               start the take again at its end instead of stopping\n"
    "  --height M           height of both rigid bodies above the floor [m] (default 0.05)\n"
    "  --fault SPEC         comma-separated: drop=P, reorder=P, invalid=P (probabilities 0..1), latency=S\n"
    "                       (seconds 0..1: frames leave S after their mid-exposure stamp)\n"
    "  --seed N             random seed of the faults (default 1)\n"
    "  --wait-client S      wait up to S seconds for a client before the take starts (default 0: start at once)\n"
    "  --play-on-request    hold the take's first frame until a client sends \"TimelinePlay\" (as Motive plays a\n"
    "                       recorded take), pause on \"TimelineStop\"; snake-controller: [mocap] play_take = true\n"
    "  --head-body NAME     a Motive take's head rigid body (default head); streamed as head, id 1\n"
    "  --tail-body NAME     its second control point's rigid body (default tail); streamed as tail, id 2\n"
    "  --up-axis y|z        the Motive take's up axis (default y); the stream is always Y-up\n"
    "The first line on stdout is: natnet-serve ready command_port=P data_port=P version=V mode=unicast|multicast\n";

[[noreturn]] void die(const std::string& msg) {
  std::cerr << "snake-natnet-serve: " << msg << "\n" << kUsage;
  std::exit(2);
}

double number(const std::string& flag, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !(x >= lo && x <= hi))
    die(flag + " " + v + " is out of range: need a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

struct Faults {
  double drop = 0, reorder = 0, invalid = 0, latency = 0;
};

Faults parse_faults(const std::string& spec) {
  Faults f;
  std::size_t at = 0;
  while (at <= spec.size()) {
    const std::size_t comma = spec.find(',', at);
    const std::string item = spec.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) die("--fault " + item + ": need KEY=VALUE (drop, reorder, invalid, latency)");
    const std::string key = item.substr(0, eq), val = item.substr(eq + 1);
    if (key == "drop") f.drop = number("--fault drop", val, 0, 1);
    else if (key == "reorder") f.reorder = number("--fault reorder", val, 0, 1);
    else if (key == "invalid") f.invalid = number("--fault invalid", val, 0, 1);
    else if (key == "latency") f.latency = number("--fault latency", val, 0, 1);
    else die("--fault " + key + ": unknown fault (drop, reorder, invalid, latency)");
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace snakecpp;
  natnet::StreamServerOptions o;
  o.bodies = {{"head", 1}, {"tail", 2}};
  std::string from;
  double rate = 120, height = 0.05, wait_client = 0;
  bool loop = false, play_on_request = false;
  unsigned seed = 1;
  Faults faults;
  mocap::MocapConfig take_cfg;  // how a Motive take is read: its rigid body names and up axis
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) die(a + " needs a value");
      return argv[++i];
    };
    if (a == "--from") from = value();
    else if (a == "--rate") rate = number(a, value(), 1, 1000);
    else if (a == "--server") o.server = value();
    else if (a == "--command-port") o.command_port = static_cast<int>(number(a, value(), 0, 65535));
    else if (a == "--data-port") o.data_port = static_cast<int>(number(a, value(), 1, 65535));
    else if (a == "--multicast") o.multicast = true;
    else if (a == "--multicast-group") o.multicast_group = value();
    else if (a == "--version") {
      const std::string v = value();
      if (v == "3.0") o.version = {3, 0};
      else if (v == "3.1") o.version = {3, 1};
      else if (v == "4.0") o.version = {4, 0};
      else if (v == "4.1") o.version = {4, 1};
      else die("--version " + v + " is not supported: need 3.0, 3.1, 4.0 or 4.1");
    } else if (a == "--loop") loop = true;
    else if (a == "--height") height = number(a, value(), -10, 10);
    else if (a == "--fault") faults = parse_faults(value());
    else if (a == "--seed") seed = static_cast<unsigned>(number(a, value(), 0, 4294967295.0));
    else if (a == "--wait-client") wait_client = number(a, value(), 0, 3600);
    else if (a == "--play-on-request") play_on_request = true;
    else if (a == "--head-body") take_cfg.head_body = value();
    else if (a == "--tail-body") take_cfg.tail_body = value();
    else if (a == "--up-axis") {
      take_cfg.up_axis = value();
      if (take_cfg.up_axis != "y" && take_cfg.up_axis != "z") die("--up-axis " + take_cfg.up_axis + ": need y or z");
    }
    else if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else die("unknown argument " + a);
  }
  if (from.empty()) die("--from FILE is required");

  natnet::RecordedTake take;
  try {
    if (take_cfg.head_body == take_cfg.tail_body) die("--head-body and --tail-body must name different rigid bodies");
    take = natnet::read_recorded_take(from, take_cfg);
  } catch (const std::exception& e) {
    std::cerr << "snake-natnet-serve: " << e.what() << "\n";
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    natnet::StreamServer server(o);
    std::printf("natnet-serve ready command_port=%d data_port=%d version=%d.%d mode=%s bodies=head:1,tail:2 "
                "frames=%zu duration=%.3f rate=%g source=%s\n",
                server.command_port(), o.data_port, o.version.major, o.version.minor,
                o.multicast ? "multicast" : "unicast", take.time.size(), take.duration(), rate, take.kind.c_str());
    std::fflush(stdout);

    const double t_wait_end = firmware::monotonic_now() + wait_client;
    while (!g_stop && wait_client > 0 && server.subscribers() == 0 && firmware::monotonic_now() < t_wait_end)
      server.serve_commands(0.01);

    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u01(0, 1);
    struct Pending {
      double due;
      natnet::FrameOfData frame;
    };
    std::deque<Pending> queue;  // frames waiting for their send time (latency, reordering)
    std::size_t dropped = 0, reordered = 0, invalid = 0;
    const double period = 1.0 / rate;
    const double t0 = firmware::monotonic_now();
    std::int32_t frame_number = 0;
    double take_t = 0;         // time into the take of frame k
    double play_started = -1;
    double paused_take_t = 0;  // take time reached before the last pause  // --play-on-request: when the take started (capture time), -1 before
    for (std::int64_t k = 0; !g_stop; ++k) {
      const double capture = t0 + static_cast<double>(k) * period;  // mid-exposure of frame k
      if (!play_on_request) {
        take_t = static_cast<double>(k) * period;
      } else if (server.playing()) {
        // The take runs from the request on, at the wall clock (not frame-counted: a request between two
        // frames starts the take at the request, within one period).
        if (play_started < 0) play_started = firmware::monotonic_now();
        take_t = std::max(0.0, capture - play_started) + paused_take_t;
      } else if (play_started >= 0) {  // paused by TimelineStop: stay where it was
        paused_take_t = take_t;
        play_started = -1;
      }
      if (take_t > take.duration()) {
        if (!loop) break;
        take_t = std::fmod(take_t, take.duration() > 0 ? take.duration() + period : period);
      }
      const natnet::TakeSample s = take.at(take.time.front() + take_t);
      natnet::FrameOfData f;
      f.frame = ++frame_number;
      const bool bad = u01(rng) < faults.invalid;
      invalid += bad ? 1 : 0;
      f.bodies[0] = natnet::floor_rigid_body(1, s.head, s.head_valid && !bad, height);
      f.bodies[1] = natnet::floor_rigid_body(2, s.tail, s.tail_valid && !bad, height);
      f.body_count = 2;
      natnet::stamp_capture(f, capture, t0, o.clock_frequency);
      if (u01(rng) < faults.drop) {
        ++dropped;
      } else {
        Pending p{capture + faults.latency, f};
        if (u01(rng) < faults.reorder) {  // goes out one period later, after the next frame
          p.due += period * 1.5;
          ++reordered;
        }
        queue.push_back(p);
      }
      // Until the next frame's capture time: answer requests, send what is due, in order of due time.
      const double next = t0 + static_cast<double>(k + 1) * period;
      for (;;) {
        double now = firmware::monotonic_now();
        std::size_t best = queue.size();
        for (std::size_t q = 0; q < queue.size(); ++q)
          if (queue[q].due <= now && (best == queue.size() || queue[q].due < queue[best].due)) best = q;
        if (best < queue.size()) {
          server.transmit(queue[best].frame);
          queue.erase(queue.begin() + static_cast<std::ptrdiff_t>(best));
          continue;
        }
        if (now >= next || g_stop) break;
        double wake = next;
        for (const auto& q : queue) wake = std::min(wake, q.due);
        server.serve_commands(std::max(0.0, wake - now));
      }
    }
    std::fprintf(stderr,
                 "snake-natnet-serve: %d frames made, %zu sent, %zu dropped, %zu reordered, %zu invalid; "
                 "%zu requests (%zu connects, %zu model definitions, %zu plays, %zu unrecognized)\n",
                 frame_number, server.stats().frames_sent, dropped, reordered, invalid, server.stats().requests,
                 server.stats().connects, server.stats().model_requests, server.stats().plays,
                 server.stats().unrecognized);
  } catch (const std::exception& e) {
    std::cerr << "snake-natnet-serve: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
