// The virtual XH430-V350-R: write rules (EEPROM lock, ranges, limits, lengths), dynamics, shutdown, watchdog,
// indirect addressing, and the chain's answers (status return level, broadcast, fast replies).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "snakecpp/dynamixel/servo_chain.hpp"

using namespace snakecpp::dynamixel;
using Bytes = std::vector<std::uint8_t>;

namespace {
ErrorCode write_value(VirtualServo& s, std::uint16_t addr, std::int64_t v, int size, double now = 0) {
  std::uint8_t b[4];
  put_le(b, static_cast<std::uint32_t>(v), size);
  return s.write(addr, b, static_cast<std::uint16_t>(size), now);
}
std::int32_t read_value(const VirtualServo& s, std::uint16_t addr, int size, bool is_signed = false) {
  std::uint8_t b[4];
  EXPECT_EQ(s.read(addr, static_cast<std::uint16_t>(size), b), ErrorCode::kNone);
  return get_value(b, size, is_signed || size == 4);
}
Packet packet_of(const Bytes& wire) {
  Parser p;
  p.push(wire.data(), wire.size());
  Packet pk;
  EXPECT_TRUE(p.next(pk));
  return pk;
}
}  // namespace

TEST(DxlServo, DefaultsFromTheEManual) {
  VirtualServo s(5, 1);
  EXPECT_EQ(read_value(s, xh430::kModelNumberAddr, 2), 1040);
  EXPECT_EQ(read_value(s, xh430::kId, 1), 5);
  EXPECT_EQ(read_value(s, xh430::kReturnDelayTime, 1), 250);
  EXPECT_EQ(read_value(s, xh430::kOperatingMode, 1), 3);
  EXPECT_EQ(read_value(s, xh430::kVelocityLimit, 4), 135);
  EXPECT_EQ(read_value(s, xh430::kShutdown, 1), 52);
  EXPECT_EQ(read_value(s, xh430::kStatusReturnLevel, 1), 2);
  EXPECT_EQ(read_value(s, xh430::kPresentPosition, 4), 2048);
}

TEST(DxlServo, EepromLockedWhileTorqueOn) {
  VirtualServo s(1, 1);
  EXPECT_EQ(write_value(s, xh430::kOperatingMode, 1, 1), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kOperatingMode, 3, 1), ErrorCode::kAccess);
  EXPECT_EQ(write_value(s, xh430::kReturnDelayTime, 0, 1), ErrorCode::kAccess);
  EXPECT_EQ(read_value(s, xh430::kOperatingMode, 1), 1);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 0, 1), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kOperatingMode, 3, 1), ErrorCode::kNone);
}

TEST(DxlServo, RangesLimitsLengthsAccess) {
  VirtualServo s(1, 1);
  EXPECT_EQ(write_value(s, xh430::kOperatingMode, 2, 1), ErrorCode::kDataRange);     // no mode 2
  EXPECT_EQ(write_value(s, xh430::kVelocityLimit, 1024, 4), ErrorCode::kDataRange);
  EXPECT_EQ(write_value(s, xh430::kModelNumberAddr, 1, 2), ErrorCode::kAccess);      // read-only
  EXPECT_EQ(write_value(s, 14, 1, 1), ErrorCode::kAccess);                           // undefined address
  EXPECT_EQ(write_value(s, xh430::kGoalPosition, 5, 2), ErrorCode::kDataLength);     // half an item
  EXPECT_EQ(write_value(s, xh430::kGoalPosition + 2, 5, 2), ErrorCode::kDataLength);
  // Position mode: Goal Position within the position limits, else Data Limit Error.
  EXPECT_EQ(write_value(s, xh430::kGoalPosition, 4096, 4), ErrorCode::kDataLimit);
  EXPECT_EQ(write_value(s, xh430::kGoalPosition, 1000, 4), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kOperatingMode, 4, 1), ErrorCode::kNone);         // extended: +-1048575
  EXPECT_EQ(write_value(s, xh430::kGoalPosition, 100000, 4), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kGoalPosition, 2000000, 4), ErrorCode::kDataRange);
  // Goal Velocity beyond Velocity Limit (135 by default): Data Limit Error.
  EXPECT_EQ(write_value(s, xh430::kGoalVelocity, 136, 4), ErrorCode::kDataLimit);
  EXPECT_EQ(write_value(s, xh430::kGoalVelocity, -135, 4), ErrorCode::kNone);
  // All or nothing: a write spanning a valid and an invalid item changes neither.
  std::uint8_t two[8];
  put_le(two, 10, 4);
  put_le(two + 4, 50, 4);  // Profile Velocity(112) ok, but written together with Profile Acceleration(108)
  EXPECT_EQ(s.write(xh430::kProfileAcceleration, two, 8), ErrorCode::kNone);
  put_le(two, 99999, 4);  // out of range
  EXPECT_EQ(s.write(xh430::kProfileAcceleration, two, 8), ErrorCode::kDataRange);
  EXPECT_EQ(read_value(s, xh430::kProfileAcceleration, 4), 10);
}

TEST(DxlServo, VelocityModeRampsWithinLimits) {
  VirtualServo s(1, 1);
  s.set_max_acceleration(0);
  ASSERT_EQ(write_value(s, xh430::kOperatingMode, xh430::kVelocityMode, 1), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kProfileAcceleration, 10, 4), ErrorCode::kNone);  // 2145.77 rev/min^2
  ASSERT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kGoalVelocity, 100, 4), ErrorCode::kNone);
  const double a = xh430::acceleration_to_rad_s2(10);  // rad/s^2
  const double v_goal = xh430::velocity_to_rad_s(100);
  double t = 0;
  for (int k = 0; k < 100; ++k) s.step(0.001, t += 0.001);  // 0.1 s: still accelerating
  const double v = s.velocity() * 2 * M_PI / 4096;
  EXPECT_NEAR(v, std::min(v_goal, a * 0.1), 1e-6);
  for (int k = 0; k < 2000; ++k) s.step(0.001, t += 0.001);
  EXPECT_NEAR(s.velocity() * 2 * M_PI / 4096, v_goal, 1e-9);
  EXPECT_EQ(read_value(s, xh430::kPresentVelocity, 4), 100);
  EXPECT_EQ(read_value(s, xh430::kMoving, 1), 1);
  EXPECT_GT(read_value(s, xh430::kPresentPosition, 4), 2048);
}

TEST(DxlServo, PositionModeReachesGoalWithoutOvershoot) {
  VirtualServo s(1, 1);
  ASSERT_EQ(write_value(s, xh430::kProfileVelocity, 50, 4), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kProfileAcceleration, 20, 4), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kGoalPosition, 3000, 4), ErrorCode::kNone);
  double t = 0, peak_v = 0, max_pos = 0;
  for (int k = 0; k < 10000; ++k) {
    s.step(0.001, t += 0.001);
    peak_v = std::max(peak_v, std::fabs(s.velocity()));
    max_pos = std::max(max_pos, s.position());
  }
  EXPECT_NEAR(s.position(), 3000, 1e-6);
  EXPECT_LE(max_pos, 3000 + 1e-6);
  EXPECT_LE(peak_v, 50 * 0.229 * 4096 / 60 + 1e-6);  // Profile Velocity
  EXPECT_EQ(read_value(s, xh430::kPresentPosition, 4), 3000);
}

TEST(DxlServo, ShutdownOnlyRebootClears) {
  VirtualServo s(1, 1);
  ASSERT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  s.inject_hardware_error(kOverloadError);
  EXPECT_FALSE(s.torque());
  EXPECT_EQ(s.error_byte(ErrorCode::kNone), kErrorAlert);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kResultFail);
  EXPECT_EQ(read_value(s, xh430::kHardwareErrorStatus, 1), kOverloadError);
  s.reboot();
  EXPECT_EQ(read_value(s, xh430::kHardwareErrorStatus, 1), 0);
  EXPECT_EQ(s.error_byte(ErrorCode::kNone), 0);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  // A bit not selected by Shutdown (63 = 52: bits 2, 4, 5) keeps the torque on but raises the alert.
  s.inject_hardware_error(kInputVoltageError);
  EXPECT_TRUE(s.torque());
  EXPECT_EQ(s.error_byte(ErrorCode::kNone), kErrorAlert);
}

TEST(DxlServo, BusWatchdogStopsAndLocksGoals) {
  VirtualServo s(1, 1);
  ASSERT_EQ(write_value(s, xh430::kOperatingMode, xh430::kVelocityMode, 1), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1, 0.0), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kGoalVelocity, 50, 4, 0.0), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kBusWatchdog, 5, 1, 0.0), ErrorCode::kNone);  // 100 ms
  double t = 0;
  for (int k = 0; k < 90; ++k) s.step(0.001, t += 0.001);
  EXPECT_FALSE(s.watchdog_error());
  EXPECT_GT(std::fabs(s.velocity()), 0);
  for (int k = 0; k < 20; ++k) s.step(0.001, t += 0.001);
  EXPECT_TRUE(s.watchdog_error());
  EXPECT_EQ(read_value(s, xh430::kBusWatchdog, 1, true), -1);
  EXPECT_EQ(s.velocity(), 0);  // no acceleration limit set: stops at once
  EXPECT_EQ(write_value(s, xh430::kGoalVelocity, 10, 4, t), ErrorCode::kDataRange);
  EXPECT_EQ(write_value(s, xh430::kBusWatchdog, 0, 1, t), ErrorCode::kNone);
  EXPECT_FALSE(s.watchdog_error());
  EXPECT_EQ(write_value(s, xh430::kGoalVelocity, 10, 4, t), ErrorCode::kNone);
}

TEST(DxlServo, IndirectAddressMapsGoals) {
  VirtualServo s(1, 1);
  ASSERT_EQ(write_value(s, xh430::kOperatingMode, xh430::kVelocityMode, 1), ErrorCode::kNone);
  for (int k = 0; k < 4; ++k) ASSERT_EQ(write_value(s, static_cast<std::uint16_t>(168 + 2 * k), 104 + k, 2), ErrorCode::kNone);
  ASSERT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kIndirectData1, 77, 4), ErrorCode::kNone);
  EXPECT_EQ(read_value(s, xh430::kGoalVelocity, 4), 77);
  EXPECT_EQ(read_value(s, xh430::kIndirectData1, 4), 77);
  EXPECT_EQ(write_value(s, xh430::kIndirectData1, 500, 4), ErrorCode::kDataLimit);  // the target's limit applies
  EXPECT_EQ(write_value(s, xh430::kIndirectData1, 5, 2), ErrorCode::kDataLength);   // half of Goal Velocity
}

TEST(DxlChain, StatusReturnLevelAndBroadcast) {
  ServoChain chain({1, 2, 3}, 1000000);
  Bytes w;
  std::vector<Reply> out;
  encode_ping(w, kBroadcastId);
  chain.handle(packet_of(w), 0, 0, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_LT(out[0].delay_s, out[1].delay_s);  // return delays accumulate
  // Status Return Level 1: reads answered, writes not; ping always.
  const std::uint8_t one = 1;
  encode_write(w, 2, xh430::kStatusReturnLevel, &one, 1);
  out.clear();
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_EQ(out.size(), 1u);
  const std::uint8_t led = 1;
  encode_write(w, 2, xh430::kLed, &led, 1);
  out.clear();
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_TRUE(out.empty());
  encode_read(w, 2, xh430::kLed, 1);
  chain.handle(packet_of(w), 0, 0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(packet_of(out[0].bytes).params, (Bytes{0, 1}));
  // Broadcast write: applied everywhere, no reply.
  encode_write(w, kBroadcastId, xh430::kLed, &led, 1);
  out.clear();
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(chain.by_id(3).get(*xh430::item_at(xh430::kLed)), 1);
  // A servo at another baud rate does not hear a 1 Mbps client.
  encode_ping(w, 1);
  chain.handle(packet_of(w), 0, 57600, out);
  EXPECT_TRUE(out.empty());
}

TEST(DxlChain, FastSyncReadReplyAndBrokenChain) {
  ServoChain chain({3, 7, 4}, 1000000);
  chain.by_id(3).set_position(166);
  chain.by_id(7).set_position(2079);
  chain.by_id(4).set_position(1023);
  for (int id : {3, 7, 4}) {
    const std::uint8_t zero = 0;
    chain.by_id(id).write(xh430::kReturnDelayTime, &zero, 1);
  }
  Bytes w;
  const std::uint8_t ids[] = {3, 7, 4};
  encode_fast_sync_read(w, 132, 4, ids, 3);
  std::vector<Reply> out;
  chain.handle(packet_of(w), 0, 0, out);
  ASSERT_EQ(out.size(), 1u);
  // Byte for byte the e-Manual's example reply.
  EXPECT_EQ(out[0].bytes, (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x19, 0x00, 0x55, 0x00, 0x03, 0xA6, 0x00, 0x00, 0x00, 0x84,
                                 0x08, 0x00, 0x07, 0x1F, 0x08, 0x00, 0x00, 0x16, 0xCA, 0x00, 0x04, 0xFF, 0x03, 0x00,
                                 0x00, 0xD1, 0x9E}));
  // Servo 7 gone: the reply stops after servo 3 and never completes.
  chain.set_absent(static_cast<std::size_t>(chain.index_of(7)), true);
  out.clear();
  chain.handle(packet_of(w), 0, 0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].bytes.size(), 16u);
  Parser p;
  p.push(out[0].bytes.data(), out[0].bytes.size());
  Packet pk;
  EXPECT_FALSE(p.next(pk));
  // Plain Sync Read: the others still answer.
  encode_sync_read(w, 132, 4, ids, 3);
  out.clear();
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_EQ(out.size(), 2u);
}

TEST(DxlChain, RegWriteActionRebootFactoryReset) {
  ServoChain chain({1}, 57600);
  Bytes w;
  std::vector<Reply> out;
  encode_action(w, 1);
  chain.handle(packet_of(w), 0, 0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(error_code(packet_of(out[0].bytes).error()), ErrorCode::kInstruction);  // nothing registered
  const std::uint8_t gp[] = {0xD0, 0x07, 0, 0};  // 2000
  encode_reg_write(w, 1, xh430::kGoalPosition, gp, 4);
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_EQ(chain.by_id(1).get(*xh430::item_at(xh430::kRegisteredInstruction)), 1);
  EXPECT_EQ(chain.by_id(1).get(*xh430::item_at(xh430::kGoalPosition)), 2048);
  encode_action(w, kBroadcastId);
  out.clear();
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(chain.by_id(1).get(*xh430::item_at(xh430::kGoalPosition)), 2000);
  // Factory reset keeping the ID restores the EEPROM defaults.
  const std::uint8_t rd = 0;
  chain.by_id(1).write(xh430::kReturnDelayTime, &rd, 1);
  encode_factory_reset(w, 1, ResetOption::kExceptId);
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_EQ(chain.by_id(1).get(*xh430::item_at(xh430::kReturnDelayTime)), 250);
  // Broadcast factory reset of everything is ignored (e-Manual).
  chain.by_id(1).write(xh430::kReturnDelayTime, &rd, 1);
  encode_factory_reset(w, kBroadcastId, ResetOption::kAll);
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_EQ(chain.by_id(1).get(*xh430::item_at(xh430::kReturnDelayTime)), 0);
}

TEST(DxlChain, AnotherModelNumberSurvivesFactoryResetAndTorqueEnablesAreCounted) {
  ServoChain chain({1, 2}, 57600);
  chain.by_id(2).set_model_number(1020);
  Bytes w;
  std::vector<Reply> out;
  auto ping_model = [&](int id) {
    out.clear();
    encode_ping(w, static_cast<std::uint8_t>(id));
    chain.handle(packet_of(w), 0, 0, out);
    EXPECT_EQ(out.size(), 1u);
    const Packet st = packet_of(out.at(0).bytes);
    return static_cast<int>(get_le(st.params.data() + 1, 2));  // error byte, then model number (LE), firmware
  };
  EXPECT_EQ(ping_model(1), 1040);
  EXPECT_EQ(ping_model(2), 1020);
  EXPECT_EQ(read_value(chain.by_id(2), xh430::kModelNumberAddr, 2), 1020);
  encode_factory_reset(w, 2, ResetOption::kExceptIdAndBaud);
  chain.handle(packet_of(w), 0, 0, out);
  EXPECT_EQ(ping_model(2), 1020);  // a reset does not change the hardware
  // Torque enables: only 0 -> 1 transitions count, by any path.
  VirtualServo& s = chain.by_id(1);
  EXPECT_EQ(s.torque_enables(), 0u);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  EXPECT_EQ(s.torque_enables(), 1u);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 0, 1), ErrorCode::kNone);
  EXPECT_EQ(write_value(s, xh430::kTorqueEnable, 1, 1), ErrorCode::kNone);
  EXPECT_EQ(s.torque_enables(), 2u);
}
