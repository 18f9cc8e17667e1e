// The bring-up tools' parts (bringup/*.hpp): the [bus] zero_offset edit of a config file, the zero offsets of a
// straight robot, the scan lines, and scan / set-id / set-baud against the emulator through a real pty.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "snakecpp/bringup/bus_identity.hpp"
#include "snakecpp/bringup/config_offsets.hpp"
#include "snakecpp/bringup/joint_watch.hpp"
#include "snakecpp/bringup/servo_scan.hpp"
#include "snakecpp/dynamixel/emulator.hpp"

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
