// The bring-up tools' parts (bringup/*.hpp): the [bus] zero_offset edit of a config file, the zero offsets of a
// straight robot, the scan lines, scan / set-id / set-baud against the emulator through a real pty, and a recording
// of emulated servos and a NatNet stream read back by the calibration's readers.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "snakecpp/bringup/bus_identity.hpp"
#include "snakecpp/bringup/config_offsets.hpp"
#include "snakecpp/bringup/joint_watch.hpp"
#include "snakecpp/bringup/servo_scan.hpp"
#include "snakecpp/bringup/take_recorder.hpp"
#include "snakecpp/calib/joint_log.hpp"
#include "snakecpp/calib/motive_csv.hpp"
#include "snakecpp/dynamixel/emulator.hpp"
#include "snakecpp/firmware/joint_bus.hpp"
#include "snakecpp/natnet/stream_server.hpp"

using namespace snakecpp;
using namespace snakecpp::bringup;

namespace {

firmware::BusConfig chain_of_three(std::vector<double> direction, std::vector<double> zero) {
  firmware::BusConfig b;
  b.ids = {1, 2, 3};
  b.direction = std::move(direction);
  b.zero_offset = std::move(zero);
  return b;
}

}  // namespace

TEST(BringupConfigEdit, ReplacesTheKeyOfItsTableOnlyAndKeepsTheComment) {
  const std::string text =
      "include = [\"a.toml\"]\n[robot]\nzero_offset = 1\n[bus]\nids = [1, 2]\nzero_offset = [0.0, 0.0]  # rad\n"
      "baud = 57600\n";
  EXPECT_EQ(set_table_key(text, "bus", "zero_offset", "[0.5, -0.25]"),
            "include = [\"a.toml\"]\n[robot]\nzero_offset = 1\n[bus]\nids = [1, 2]\nzero_offset = [0.5, -0.25]  # rad\n"
            "baud = 57600\n");
}

TEST(BringupConfigEdit, ReplacesAnArrayOverSeveralLines) {
  const std::string text = "[bus]\nzero_offset = [\n  0.0,  # head\n  0.0,\n]\nbaud = 57600\n";
  EXPECT_EQ(set_table_key(text, "bus", "zero_offset", "[1.0, 2.0]"), "[bus]\nzero_offset = [1.0, 2.0]\nbaud = 57600\n");
}

TEST(BringupConfigEdit, AddsTheKeyUnderTheHeaderOrAppendsTheTable) {
  EXPECT_EQ(set_table_key("[bus]  # servos\nbaud = 57600\n[mocap]\n", "bus", "zero_offset", "[0.1]"),
            "[bus]  # servos\nzero_offset = [0.1]\nbaud = 57600\n[mocap]\n");
  EXPECT_EQ(set_table_key("include = [\"x.toml\"]", "bus", "zero_offset", "[0.1]"),
            "include = [\"x.toml\"]\n\n[bus]\nzero_offset = [0.1]\n");
  // A key of the same name under [[bus.something]] or another table is not the one.
  EXPECT_EQ(set_table_key("[busy]\nzero_offset = 3\n", "bus", "zero_offset", "[0.1]"),
            "[busy]\nzero_offset = 3\n\n[bus]\nzero_offset = [0.1]\n");
}

TEST(BringupConfigEdit, NumberListsStayInsideTheirRange) {
  EXPECT_EQ(toml_number_list({0.01, -0.02, 0.0}), "[0.010000, -0.020000, 0.000000]");
  // -pi cut toward zero: within [bus] zero_offset's range -pi..pi once read back.
  const std::string s = toml_number_list({-kPi<double>});
  EXPECT_LE(std::abs(std::stod(s.substr(1))), kPi<double>);
}

TEST(BringupZeroOffsets, AreThePresentServoAnglesWhateverTheDirection) {
  const firmware::JointMap map(2, chain_of_three({1, -1, 1}, {0.3, 0.3, 0.3}));
  const std::vector<std::int32_t> raw = {2048 + 100, 2048 - 200, 2048};
  const std::vector<double> z = straight_zero_offsets(map, raw);
  ASSERT_EQ(z.size(), 3u);
  for (int s = 0; s < 3; ++s) {
    EXPECT_DOUBLE_EQ(z[static_cast<std::size_t>(s)], dynamixel::xh430::position_to_rad(raw[static_cast<std::size_t>(s)]));
    // With these offsets the joint map reads every joint as 0.
    const firmware::JointMap zeroed(2, chain_of_three({1, -1, 1}, z));
    EXPECT_NEAR(zeroed.angle(s, raw[static_cast<std::size_t>(s)]), 0.0, 1e-12);
  }
}

TEST(BringupZeroOffsets, RefuseAMultiTurnPositionNamingTheJoint) {
  const firmware::JointMap map(2, chain_of_three({1, 1, 1}, {0, 0, 0}));
  try {
    straight_zero_offsets(map, {2048, 2048 + 4096, 2048});
    FAIL() << "no refusal";
  } catch (const BringupError& e) {
    EXPECT_EQ(e.exit, BringupExit::kRefused);
    EXPECT_NE(std::string(e.what()).find("joint 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-pi..pi"), std::string::npos) << e.what();
  }
}

TEST(BringupScan, LinesNameTheModelOrSayItIsRefused) {
  EXPECT_EQ(describe_found({57600, 1, 1040, 46}), "baud 57600  id   1  model 1040  XH430-V350  firmware 46");
  EXPECT_EQ(describe_found({1000000, 12, 77, 41}),
            "baud 1000000  id  12  model 77  unknown model 77 (not accepted by snake-controller)  firmware 41");
  EXPECT_NE(found_json({{57600, 3, 1020, 46}}).find("\"model\": \"XM430-W350\", \"accepted\": true"), std::string::npos);
  // Slower rates listen longer; every window covers 253 replies with the longest Return Delay Time.
  EXPECT_GT(broadcast_window_s(9600, 0), broadcast_window_s(57600, 0));
  EXPECT_GT(broadcast_window_s(4500000, 0), 253 * 254 * 2e-6);
}

TEST(BringupEmulated, ScanFindsServosAtTwoRatesAndSetIdRefusesADuplicate) {
  dynamixel::EmulatorOptions eo;
  eo.ids = {1, 2, 3};
  eo.baud = 57600;
  eo.models = {{2, 1020}};
  eo.bauds = {{3, 1000000}};
  dynamixel::Emulator emu(eo);
  dynamixel::Bus bus;
  dynamixel::BusOptions bo;
  bo.serial.baud = 57600;
  bo.serial.latency_allowance_s = 0.05;
  bus.open(emu.port_path(), bo);
  ScanRange range;
  range.bauds = {57600, 1000000};
  const std::vector<FoundServo> found = scan_servos(bus, range);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].id, 1);
  EXPECT_EQ(found[1].model_number, 1020);
  EXPECT_EQ(found[2].id, 3);
  EXPECT_EQ(found[2].baud, 1000000);

  bus.port().set_baud(57600);
  try {
    set_servo_id(bus, 1, 2);
    FAIL() << "a duplicate ID was not refused";
  } catch (const BringupError& e) {
    EXPECT_EQ(e.exit, BringupExit::kRefused);
    EXPECT_NE(std::string(e.what()).find("--new-id 2"), std::string::npos) << e.what();
  }
  const IdentityChange c = set_servo_id(bus, 1, 7);
  EXPECT_EQ(c.id, 7);
  EXPECT_TRUE(bus.ping(7).ok());
  EXPECT_FALSE(bus.ping(1).ok());
  const IdentityChange b = set_servo_baud(bus, 7, 1000000);
  EXPECT_EQ(b.baud, 1000000);
  EXPECT_EQ(bus.port().baud(), 1000000);
  EXPECT_TRUE(bus.ping(7).ok());
  EXPECT_EQ(emu.state(7).model_number, 1040);
}

TEST(BringupEmulated, AServoRateMustBeAnXh430Rate) {
  dynamixel::EmulatorOptions eo;
  eo.ids = {1};
  eo.bauds = {{1, 12345}};
  EXPECT_THROW(dynamixel::Emulator{eo}, std::invalid_argument);
  EXPECT_EQ(dynamixel::parse_servo_baud("4=1000000"), (std::pair<int, int>{4, 1000000}));
  EXPECT_THROW(dynamixel::parse_servo_baud("4=1000"), std::invalid_argument);
}

namespace {

/// A NatNet server streaming at 120 Hz from its own thread: head at x = 1 mm x frame number (so a row names its
/// frame), the tail untracked in every 10th frame, each frame stamped as captured `latency` before it is sent.
struct StreamThread {
  natnet::StreamServer server;
  std::atomic<bool> run{true};
  std::mutex m;
  std::vector<double> capture;  ///< capture time of frame k on the monotonic clock [s] (index = frame number)
  std::thread thread;
  explicit StreamThread(double latency) : server(options()) {
    thread = std::thread([this, latency] {
      double next = firmware::monotonic_now();
      for (std::int32_t k = 1; run; ++k) {
        next += 1.0 / 120;
        while (firmware::monotonic_now() < next) server.serve_commands(0.001);
        natnet::FrameOfData f;
        f.frame = k;
        f.body_count = 2;
        f.bodies[0] = natnet::floor_rigid_body(1, {0.001 * k, 0.2, 0.3}, true, 0.05);
        f.bodies[1] = natnet::floor_rigid_body(2, {-0.5, 0.1, -1.0}, k % 10 != 0, 0.05);
        const double now = firmware::monotonic_now();
        f.stamp_mid_exposure = server.ticks_now() - static_cast<std::uint64_t>(latency * 1e7);
        {
          std::lock_guard<std::mutex> lock(m);
          capture.resize(static_cast<std::size_t>(k) + 1);
          capture[static_cast<std::size_t>(k)] = now - latency;
        }
        server.transmit(f);
      }
    });
  }
  ~StreamThread() {
    run = false;
    thread.join();
  }
  static natnet::StreamServerOptions options() {
    natnet::StreamServerOptions o;
    o.command_port = 0;
    o.bodies = {{"head", 1}, {"tail", 2}};
    return o;
  }
};

}  // namespace

TEST(BringupRecord, WritesBothFilesOnOneClockForTheCalibrationReaders) {
  dynamixel::EmulatorOptions eo;
  eo.ids = {1, 2, 3, 4, 5};  // n = 3
  eo.baud = 1000000;
  eo.return_delay = 0;
  dynamixel::Emulator emu(eo);
  const std::vector<double> direction = {1, -1, 1, 1, -1}, zero = {0.1, 0.0, 0.0, 0.0, -0.2};
  const std::vector<double> servo = {0.35, -0.2, 0.05, 0.5, -0.6};  // servo angles [rad]
  for (int s = 0; s < 5; ++s) emu.set_position(s + 1, servo[static_cast<std::size_t>(s)]);
  firmware::BusConfig bc;
  bc.ids = eo.ids;
  bc.direction = direction;
  bc.zero_offset = zero;
  bc.baud = eo.baud;
  bc.latency_allowance = 0.05;
  const firmware::JointMap map(3, bc);
  dynamixel::Bus bus;
  bus.open(emu.port_path(), firmware::bus_options(bc));

  const double latency = 0.015;
  StreamThread stream(latency);
  mocap::MocapConfig mc;
  mc.command_port = stream.server.command_port();
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("snakecpp_record_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(dir);
  double before = 0;
  {
    TakeRecorder rec(bus, map, true, mc);
    ASSERT_TRUE(rec.start(nullptr));
    rec.open(dir);
    EXPECT_THROW(rec.open(dir), BringupError);  // the files exist now: never overwritten
    int progress = 0;
    before = firmware::monotonic_now();
    const RecordStop why = rec.run(1.5, 50, [](RecordStop&) { return false; },
                                   [&](const RecordCounts&) { ++progress; });
    EXPECT_EQ(why, RecordStop::kDuration);
    EXPECT_EQ(progress, 1);  // once a second
    const RecordCounts c = rec.counts();
    EXPECT_NEAR(c.elapsed, 1.5, 0.05);
    EXPECT_NEAR(c.latency_mean, latency, 2e-3);
    EXPECT_EQ(c.failed_reads, 0);
    EXPECT_EQ(c.unstamped, 0);
  }
  for (int s = 0; s < 5; ++s) EXPECT_FALSE(emu.state(s + 1).torque);

  // joints.csv: 50 Hz, each reading direction x (servo - zero), as watch shows it.
  const calib::JointLog log = calib::read_joint_log(dir + "/joints.csv", 3);
  EXPECT_NEAR(static_cast<double>(log.t.size()), 75, 4);
  EXPECT_GE(log.t.front(), 0.0);
  EXPECT_LT(log.t.front(), 0.01);
  const double pulse = 2 * kPi<double> / 4096;
  for (std::size_t k = 0; k < log.t.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      const std::size_t s = static_cast<std::size_t>(2 * i);
      EXPECT_NEAR(log.yaw[k][static_cast<std::size_t>(i)], direction[s] * (servo[s] - zero[s]), pulse);
    }
  EXPECT_NEAR(log.max_abs_pitch.front(), std::max(0.2, 0.5), pulse);  // |-1 x (-0.2 - 0)|, |1 x 0.5|

  // take.csv: 120 Hz; a row's time is its frame's capture on the recorder's clock (t0 = the start of run()).
  calib::MocapConfig cm;
  const calib::MotiveTake take = calib::read_motive_csv(dir + "/take.csv", cm);
  EXPECT_NEAR(static_cast<double>(take.time.size()), 180, 8);
  std::vector<double> capture;
  {
    std::lock_guard<std::mutex> lock(stream.m);
    capture = stream.capture;
  }
  int untracked = 0, checked = 0, on_time = 0;
  for (std::size_t r = 0; r < take.time.size(); ++r) {
    ASSERT_TRUE(take.head.valid[r]);
    const long k = std::lround(take.head.x[r] / 0.001);
    ASSERT_GT(k, 0);
    ASSERT_LT(static_cast<std::size_t>(k), capture.size());
    EXPECT_EQ(take.tail.valid[r] != 0, k % 10 != 0) << "frame " << k;
    untracked += take.tail.valid[r] ? 0 : 1;
    const double t0 = capture[static_cast<std::size_t>(k)] - take.time[r];  // the recorder's start, as this row says
    ++checked;
    on_time += (t0 > before - 1e-3 && t0 < before + 2e-3) ? 1 : 0;  // arrival late by a scheduling delay at most
  }
  EXPECT_NEAR(untracked, static_cast<int>(take.time.size()) / 10, 2);
  EXPECT_GE(on_time, checked * 95 / 100) << on_time << " of " << checked;
  std::filesystem::remove_all(dir);
}
