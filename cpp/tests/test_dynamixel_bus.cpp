// The driver (Bus) against the emulator through a real pseudo-terminal: every instruction, the groups of the
// control loop, virtual time, the watchdog, and every injected fault ending in a successful retry or a clear
// error that names the servo.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/dynamixel/emulator.hpp"

using namespace snakecpp::dynamixel;

namespace {
constexpr int kBaud = 1000000;

EmulatorOptions emu_options(std::vector<int> ids, bool virtual_time = true) {
  EmulatorOptions o;
  o.ids = std::move(ids);
  o.baud = kBaud;
  o.virtual_time = virtual_time;
  o.return_delay = 0;
  return o;
}
BusOptions bus_options(int baud = kBaud) {
  BusOptions o;
  o.serial.baud = baud;
  // Generous: CI machines are loaded (two cores shared by parallel builds) and the emulator's thread must be
  // scheduled within the timeout; the control loop sets its own allowance.
  o.serial.latency_allowance_s = 0.1;
  o.retries = 2;
  return o;
}
}  // namespace

TEST(DxlBus, PingScanModelNumber) {
  Emulator emu(emu_options({1, 2, 3, 5}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  PingInfo info;
  BusStatus st = bus.ping(2, &info);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(info.model_number, xh430::kModelNumber);
  EXPECT_EQ(info.firmware, 46);
  EXPECT_EQ(st.attempts, 1);
  st = bus.ping(4);
  EXPECT_EQ(st.fault, Fault::kTimeout);
  EXPECT_EQ(st.id, 4);
  EXPECT_EQ(st.attempts, 3);
  EXPECT_NE(st.message().find("servo 4: timeout"), std::string::npos) << st.message();
  const auto found = bus.scan(0, 8);
  ASSERT_EQ(found.size(), 4u);
  EXPECT_EQ(found[3].id, 5);
  const auto bc = bus.broadcast_ping(0.1);
  ASSERT_EQ(bc.size(), 4u);
  EXPECT_EQ(bc[0].id, 1);
  EXPECT_EQ(bc[0].model_number, 1040);
}

TEST(DxlBus, ReadWriteByNameAndServoErrors) {
  Emulator emu(emu_options({7}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  std::int32_t v = 0;
  ASSERT_TRUE(bus.read(7, "Model Number", &v).ok());
  EXPECT_EQ(v, 1040);
  ASSERT_TRUE(bus.write(7, "operating_mode", xh430::kVelocityMode).ok());
  ASSERT_TRUE(bus.write(7, "Torque Enable", 1).ok());
  BusStatus st = bus.write(7, "Operating Mode", xh430::kPositionMode);  // EEPROM locked
  EXPECT_EQ(st.fault, Fault::kServoError);
  EXPECT_EQ(error_code(st.error), ErrorCode::kAccess);
  EXPECT_EQ(st.attempts, 1);  // an answer is not retried
  EXPECT_NE(st.message().find("servo 7: Access Error"), std::string::npos) << st.message();
  st = bus.write(7, "Goal Velocity", 500);  // beyond Velocity Limit 135
  EXPECT_EQ(error_code(st.error), ErrorCode::kDataLimit);
  EXPECT_THROW(bus.write(7, "Goal Velocity", 5000), std::invalid_argument);  // outside the item's range
  EXPECT_THROW(bus.write(7, "Present Position", 0), std::invalid_argument);  // read-only
  EXPECT_THROW(bus.read(7, "no such item", &v), std::invalid_argument);
  ASSERT_TRUE(bus.write(7, "Goal Velocity", -100).ok());
  ASSERT_TRUE(bus.read(7, "Goal Velocity", &v).ok());
  EXPECT_EQ(v, -100);
  // Reg Write + Action, Reboot.
  std::uint8_t d[4];
  put_le(d, 50, 4);
  ASSERT_TRUE(bus.reg_write(7, xh430::kGoalVelocity, d, 4).ok());
  ASSERT_TRUE(bus.read(7, "Goal Velocity", &v).ok());
  EXPECT_EQ(v, -100);
  ASSERT_TRUE(bus.action(kBroadcastId).ok());
  ASSERT_TRUE(bus.read(7, "Goal Velocity", &v).ok());
  EXPECT_EQ(v, 50);
  ASSERT_TRUE(bus.reboot(7).ok());  // acknowledged at once, then the servo boots, deaf
  EXPECT_EQ(bus.ping(7).fault, Fault::kTimeout);
  emu.advance(EmulatorOptions{}.reboot_time + 0.01);
  ASSERT_TRUE(bus.read(7, "Torque Enable", &v).ok());
  EXPECT_EQ(v, 0);
  ASSERT_TRUE(bus.factory_reset(7, ResetOption::kExceptIdAndBaud).ok());
  ASSERT_TRUE(bus.read(7, "Operating Mode", &v).ok());
  EXPECT_EQ(v, xh430::kPositionMode);
}

TEST(DxlBus, StuffedValuesSurviveThePty) {
  Emulator emu(emu_options({1}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  // Homing Offset -131073 = bytes FF FF FD FF: the write is stuffed, the read reply is stuffed.
  ASSERT_TRUE(bus.write(1, "Homing Offset", -131073).ok());
  std::int32_t v = 0;
  ASSERT_TRUE(bus.read(1, "Homing Offset", &v).ok());
  EXPECT_EQ(v, -131073);
  EXPECT_EQ(bus.last_reply().wire_size, status_bytes(4) + 1);  // one stuffing byte
  const std::uint8_t raw[] = {0xFF, 0xFF, 0xFD, 0xFD};
  ASSERT_TRUE(bus.write(1, xh430::kIndirectData1, raw, 4).ok());
  std::uint8_t back[4] = {};
  ASSERT_TRUE(bus.read(1, xh430::kIndirectData1, 4, back).ok());
  EXPECT_EQ(std::vector<std::uint8_t>(back, back + 4), std::vector<std::uint8_t>(raw, raw + 4));
}

TEST(DxlBus, SyncGroupsAndVirtualTime) {
  std::vector<int> ids;
  for (int i = 1; i <= 17; ++i) ids.push_back(i);
  Emulator emu(emu_options(ids));
  Bus bus;
  bus.open(emu.port_path(), bus_options(kBaud));
  std::vector<std::uint8_t> u8ids(ids.begin(), ids.end());
  for (int id : ids) {
    ASSERT_TRUE(bus.write(static_cast<std::uint8_t>(id), "Operating Mode", id % 2 ? xh430::kVelocityMode : xh430::kPositionMode).ok());
    ASSERT_TRUE(bus.write(static_cast<std::uint8_t>(id), "Torque Enable", 1).ok());
  }
  SyncReadGroup state(xh430::kPresentVelocity, 8, u8ids);
  SyncWriteGroup vel(xh430::kGoalVelocity, 4, u8ids);
  const Item& gv = xh430::item("Goal Velocity");
  for (std::size_t i = 0; i < ids.size(); ++i) vel.set(i, gv, ids[i] % 2 ? 8 * static_cast<int>(i) : 0);  // <= 128 < Velocity Limit 135
  ASSERT_TRUE(vel.write(bus).ok());  // position-mode servos accept a goal velocity too (unused there)
  SyncWriteGroup pos(xh430::kGoalPosition, 4, u8ids);
  const Item& gp = xh430::item("Goal Position");
  for (std::size_t i = 0; i < ids.size(); ++i) pos.set(i, gp, 2048 + 20 * static_cast<int>(i));
  ASSERT_TRUE(pos.write(bus).ok());
  for (int k = 0; k < 100; ++k) emu.advance(0.01);  // 1 s
  EXPECT_NEAR(emu.time(), 1.0, 1e-9);
  BusStatus st = state.read(bus);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(state.last_was_fast());
  const Item& pp = xh430::item("Present Position");
  const Item& pv = xh430::item("Present Velocity");
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] % 2) {
      EXPECT_EQ(state.value(i, pv), 8 * static_cast<int>(i)) << "servo " << ids[i];
      const double expect = 2048 + 8 * static_cast<int>(i) * 0.229 * 4096 / 60 * 1.0;
      EXPECT_NEAR(state.value(i, pp), expect, 2) << "servo " << ids[i];
    } else {
      EXPECT_EQ(state.value(i, pp), 2048 + 20 * static_cast<int>(i)) << "servo " << ids[i];
      EXPECT_EQ(state.value(i, pv), 0);
    }
  }
  // The same through plain Sync Read.
  std::vector<std::uint8_t> plain(ids.size() * 8);
  ASSERT_TRUE(bus.sync_read(xh430::kPresentVelocity, 8, u8ids.data(), u8ids.size(), plain.data()).ok());
  for (std::size_t i = 0; i < ids.size(); ++i)
    EXPECT_EQ(std::vector<std::uint8_t>(plain.begin() + 8 * i, plain.begin() + 8 * i + 8),
              std::vector<std::uint8_t>(state.data(i), state.data(i) + 8));
  // Bulk read / fast bulk read / bulk write.
  std::uint8_t ledv = 1;
  const BulkEntry bw[] = {{3, xh430::kLed, 1, &ledv}, {4, xh430::kLed, 1, &ledv}};
  ASSERT_TRUE(bus.bulk_write(bw, 2).ok());
  const BulkEntry br[] = {{3, xh430::kLed, 1, nullptr}, {4, xh430::kPresentPosition, 4, nullptr}};
  std::uint8_t out[5] = {};
  for (bool fast : {false, true}) {
    ASSERT_TRUE(bus.bulk_read(br, 2, out, nullptr, fast).ok());
    EXPECT_EQ(out[0], 1);
    EXPECT_EQ(get_value(out + 1, 4, true), 2048 + 20 * 3);
  }
}

// The hardware-in-the-loop hooks: a plant outside the emulator steps once per Sync Write (wait_sync_writes) and
// sets the outputs it measured (set_output), which Present Position / Velocity then report, quantised.
TEST(DxlBus, ExternalPlantStepsOnSyncWritesAndSetsTheOutputs) {
  Emulator emu(emu_options({1, 2}));
  Bus bus;
  bus.open(emu.port_path(), bus_options(kBaud));
  EXPECT_EQ(emu.wait_sync_writes(0, 0.01), 0u);  // nothing sent: the wait times out with the count unchanged
  const std::uint8_t ids[] = {1, 2};
  SyncWriteGroup vel(xh430::kGoalVelocity, 4, std::vector<std::uint8_t>(ids, ids + 2));
  vel.set(0, xh430::item("Goal Velocity"), 10);
  vel.set(1, xh430::item("Goal Velocity"), -10);
  std::size_t seen = 0;
  for (int k = 1; k <= 3; ++k) {
    std::thread writer([&] { ASSERT_TRUE(vel.write(bus).ok()); });
    const std::size_t now = emu.wait_sync_writes(seen, 2.0);
    writer.join();
    EXPECT_EQ(now, seen + 1);
    seen = now;
  }
  EXPECT_EQ(emu.stats().sync_writes, 3u);
  ASSERT_TRUE(bus.write(1, "Goal Velocity", 5).ok());  // a plain Write is not a cycle's Sync Write
  EXPECT_EQ(emu.stats().sync_writes, 3u);

  // 0.1 rad and 0.5 rad/s from outside: 0.1 * 4096 / 2pi = 65.19 pulses, 0.5 rad/s = 20.85 units of 0.229 rev/min.
  emu.set_output(1, 0.1, 0.5);
  emu.set_output(2, -0.2, 0.0);
  std::int32_t pos = 0, v = 0;
  ASSERT_TRUE(bus.read(1, "Present Position", &pos).ok());
  ASSERT_TRUE(bus.read(1, "Present Velocity", &v).ok());
  EXPECT_EQ(pos, 2048 + 65);
  EXPECT_EQ(v, 21);
  ASSERT_TRUE(bus.read(2, "Present Position", &pos).ok());
  EXPECT_EQ(pos, 2048 - 130);
  EXPECT_THROW(emu.set_output(1, std::nan(""), 0.0), std::invalid_argument);
  EXPECT_THROW(emu.set_output(9, 0.0, 0.0), std::invalid_argument);

  // Lock-step: the read after a Sync Write waits behind the gate until the plant has stepped, and then sees the step.
  emu.gate_on_sync_write(true);
  ASSERT_TRUE(vel.write(bus).ok());
  ASSERT_EQ(emu.wait_sync_writes(seen, 2.0), seen + 1);
  std::int32_t after = 0;
  std::thread reader([&] { ASSERT_TRUE(bus.read(1, "Present Position", &after).ok()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // "the step": the read is waiting meanwhile
  emu.set_output(1, 0.3, 0.0);
  emu.open_gate();
  reader.join();
  EXPECT_EQ(after, 2048 + 196);  // 0.3 rad = 195.6 pulses: the plant's output, not the one before the step
  EXPECT_EQ(emu.stats().gate_waits, 1u);
}

TEST(DxlBus, EachInjectedFaultIsRetried) {
  Emulator emu(emu_options({1, 2, 3}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  const std::uint8_t ids[] = {1, 2, 3};
  std::uint8_t out[24];
  for (FaultKind k : {FaultKind::kDrop, FaultKind::kCrc, FaultKind::kGarbage}) {
    emu.inject(k, 1);
    BusStatus st = bus.ping(1);
    EXPECT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(st.attempts, k == FaultKind::kGarbage ? 1 : 2) << static_cast<int>(k);  // garbage: parser resyncs
    emu.inject(k, 1);
    st = bus.fast_sync_read(xh430::kPresentVelocity, 8, ids, 3, out);
    EXPECT_TRUE(st.ok()) << st.message();
    emu.inject(k, 1);
    st = bus.sync_read(xh430::kPresentVelocity, 8, ids, 3, out);
    EXPECT_TRUE(st.ok()) << st.message();
  }
  // An instruction corrupted on the way in: the servo answers CRC Error, which the driver retries.
  emu.inject(FaultKind::kRxCrc, 1);
  BusStatus crc = bus.ping(2);
  EXPECT_TRUE(crc.ok()) << crc.message();
  EXPECT_EQ(crc.attempts, 2);
  emu.inject(FaultKind::kRxCrc, 3);
  crc = bus.write(2, "LED", 1);
  EXPECT_EQ(crc.fault, Fault::kServoError);
  EXPECT_EQ(error_code(crc.error), ErrorCode::kCrc);
  EXPECT_EQ(crc.attempts, 3);
  EXPECT_NE(crc.message().find("servo 2: CRC Error"), std::string::npos) << crc.message();
  EXPECT_EQ(emu.stats().rx_corrupted, 4u);
  // Late replies: the first attempt times out, the retry succeeds, the late packet is ignored later.
  FaultConfig f;
  f.late_s = 0.3;  // later than the 0.1 s allowance
  emu.set_faults(f);
  emu.inject(FaultKind::kLate, 1);
  BusStatus st = bus.ping(2);
  EXPECT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(st.attempts, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(350));  // the late reply arrives meanwhile
  std::int32_t v = 0;
  st = bus.read(2, "Model Number", &v);
  EXPECT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(v, 1040);
  // Too many faults in a row: a clear error naming the servo, not a hang.
  emu.inject(FaultKind::kDrop, 3);
  st = bus.ping(3);
  EXPECT_EQ(st.fault, Fault::kTimeout);
  EXPECT_EQ(st.id, 3);
  EXPECT_EQ(st.attempts, 3);
  emu.inject(FaultKind::kCrc, 3);
  st = bus.read(3, "Present Position", &v);
  EXPECT_EQ(st.fault, Fault::kCorrupt);
  EXPECT_NE(st.message().find("servo 3: corrupt reply"), std::string::npos) << st.message();
  EXPECT_GE(bus.stats().retries, 6u);
}

// What every transaction shares (one wait-and-retry loop): the counters tell what each attempt met, and a
// plain Sync Read asks again only the servo that did not answer while the others' data are kept.
TEST(DxlBus, RetriesAskOnlyTheMissingServoAndEveryAttemptIsCounted) {
  Emulator emu(emu_options({1, 2, 3}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  ASSERT_TRUE(bus.write(1, "Torque Enable", 1).ok());
  BusStats before = bus.stats();
  EXPECT_EQ(bus.write(1, "Operating Mode", xh430::kPositionMode).fault, Fault::kServoError);  // EEPROM locked
  EXPECT_EQ(bus.stats().servo_errors, before.servo_errors + 1);
  EXPECT_EQ(bus.stats().retries, before.retries);  // an answer is not asked again
  before = bus.stats();
  emu.inject(FaultKind::kDrop, 1);
  EXPECT_EQ(bus.ping(3).attempts, 2);
  EXPECT_EQ(bus.stats().transactions, before.transactions + 1);
  EXPECT_EQ(bus.stats().retries, before.retries + 1);
  EXPECT_EQ(bus.stats().timeouts, before.timeouts + 1);

  emu.set_absent(2, true);
  const std::uint8_t ids[] = {1, 2, 3};
  std::uint8_t out[3 * 4];
  std::fill(out, out + sizeof out, 0xEE);
  std::uint8_t errors[3] = {0xAA, 0xAA, 0xAA};
  before = bus.stats();
  const BusStatus st = bus.sync_read(xh430::kPresentPosition, 4, ids, 3, out, errors);
  EXPECT_EQ(st.fault, Fault::kTimeout);
  EXPECT_EQ(st.id, 2) << st.message();
  EXPECT_EQ(st.attempts, 3);
  std::vector<std::uint8_t> only2;
  const std::uint8_t id2 = 2;
  encode_sync_read(only2, xh430::kPresentPosition, 4, &id2, 1);
  EXPECT_EQ(bus.last_sent(), only2);  // the retries asked servo 2 alone
  EXPECT_EQ(get_value(out, 4, true), emu.state(1).present_position);
  EXPECT_EQ(get_value(out + 8, 4, true), emu.state(3).present_position);
  EXPECT_EQ(std::vector<std::uint8_t>(out + 4, out + 8), std::vector<std::uint8_t>(4, 0xEE));  // no data, none written
  EXPECT_EQ(errors[0], 0);
  EXPECT_EQ(errors[1], 0xAA);
  EXPECT_EQ(errors[2], 0);
  const BusStats& after = bus.stats();
  EXPECT_EQ(after.transactions, before.transactions + 1);
  EXPECT_EQ(after.retries, before.retries + 2);
  EXPECT_EQ(after.timeouts, before.timeouts + 3);
  EXPECT_EQ(after.corrupt, before.corrupt);
  EXPECT_EQ(after.servo_errors, before.servo_errors);
}

TEST(DxlBus, ProbabilisticFaultsEndInSuccessOrClearError) {
  EmulatorOptions eo = emu_options({1, 2, 3, 4});
  eo.faults.drop = 0.1;
  eo.faults.crc = 0.1;
  eo.faults.garbage = 0.1;
  eo.faults.seed = 42;
  Emulator emu(eo);
  BusOptions bo = bus_options();
  bo.retries = 3;
  Bus bus;
  bus.open(emu.port_path(), bo);
  SyncReadGroup g(xh430::kPresentVelocity, 8, {1, 2, 3, 4});
  int ok = 0, failed = 0;
  for (int k = 0; k < 100; ++k) {
    const BusStatus st = g.read(bus);
    if (st.ok()) {
      ++ok;
    } else {
      ++failed;
      EXPECT_TRUE(st.id >= 1 && st.id <= 4) << st.message();
      EXPECT_TRUE(st.fault == Fault::kTimeout || st.fault == Fault::kCorrupt) << st.message();
    }
  }
  EXPECT_GE(ok, 95);  // P(4 faulty attempts in a row) is small
  const EmulatorStats s = emu.stats();
  EXPECT_GT(s.dropped + s.corrupted + s.garbage, 10u);
}

TEST(DxlBus, VanishedServoIsNamedAndFastReadFallsBack) {
  EmulatorOptions eo = emu_options({1, 2, 3});
  eo.faults.vanish.push_back({2, 0.5});
  Emulator emu(eo);
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  SyncReadGroup g(xh430::kPresentVelocity, 8, {1, 2, 3});
  ASSERT_TRUE(g.read(bus).ok());
  emu.advance(0.6);
  EXPECT_FALSE(emu.state(2).present);
  const BusStatus st = g.read(bus);
  EXPECT_FALSE(st.ok());
  EXPECT_EQ(st.id, 2) << st.message();
  EXPECT_EQ(st.fault, Fault::kTimeout);
  EXPECT_FALSE(g.last_was_fast());  // the plain read named the missing servo
  EXPECT_EQ(g.fallbacks(), 1u);
  EXPECT_FALSE(bus.ping(2).ok());
  EXPECT_TRUE(bus.ping(3).ok());
  // A fast read alone names the servo that broke the chain, from the valid per-servo CRCs before it.
  const std::uint8_t ids[] = {1, 2, 3};
  std::uint8_t out[24];
  const BusStatus fast = bus.fast_sync_read(xh430::kPresentVelocity, 8, ids, 3, out);
  EXPECT_EQ(fast.fault, Fault::kTimeout);
  EXPECT_EQ(fast.id, 2) << fast.message();
}

TEST(DxlBus, OverloadRaisesAlertTorqueOffRebootClears) {
  EmulatorOptions eo = emu_options({1, 2});
  eo.faults.overload.push_back({1, 0.2});
  Emulator emu(eo);
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  for (std::uint8_t id : {1, 2}) ASSERT_TRUE(bus.write(id, "Torque Enable", 1).ok());
  emu.advance(0.3);
  std::int32_t hw = 0;
  BusStatus st = bus.read(1, "Hardware Error Status", &hw);
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st.alert());
  EXPECT_EQ(hw, kOverloadError);
  EXPECT_NE(st.message().find("hardware alert"), std::string::npos);
  EXPECT_FALSE(emu.state(1).torque);
  EXPECT_TRUE(emu.state(2).torque);
  st = bus.write(1, "Torque Enable", 1);
  EXPECT_EQ(error_code(st.error), ErrorCode::kResultFail);
  SyncReadGroup g(xh430::kPresentVelocity, 8, {1, 2});
  st = g.read(bus);
  EXPECT_TRUE(st.ok());
  EXPECT_TRUE(st.alert());
  EXPECT_EQ(st.id, 1);
  ASSERT_TRUE(bus.reboot(1).ok());
  emu.advance(EmulatorOptions{}.reboot_time + 0.01);  // it boots
  st = bus.read(1, "Hardware Error Status", &hw);
  EXPECT_FALSE(st.alert());
  EXPECT_EQ(hw, 0);
  EXPECT_TRUE(bus.write(1, "Torque Enable", 1).ok());
}

// A device that goes away under an open bus (the USB adapter unplugged; here the emulator and its pseudo-terminal
// end) fails every call with Fault::kPort and the port's errno, as a status: nothing is thrown, nothing retried.
TEST(DxlBus, ADeviceThatGoesAwayIsAPortFaultNotAnException) {
  auto emu = std::make_unique<Emulator>(emu_options({1, 2}));
  Bus bus;
  bus.open(emu->port_path(), bus_options());
  ASSERT_TRUE(bus.ping(1).ok());
  emu.reset();  // the master side closes: the device is gone
  BusStatus st;
  EXPECT_NO_THROW(st = bus.ping(1));
  EXPECT_EQ(st.fault, Fault::kPort) << st.message();
  EXPECT_NE(st.os_error, 0);
  EXPECT_EQ(st.attempts, 1);
  EXPECT_NE(st.message().find("the serial port failed"), std::string::npos) << st.message();
  const std::uint8_t ids[2] = {1, 2}, data[8] = {};
  EXPECT_EQ(bus.sync_write(xh430::kGoalVelocity, 4, ids, 2, data).fault, Fault::kPort);
  EXPECT_EQ(bus.stats().port_errors, 2u);
  EXPECT_EQ(bus.stats().retries, 0u);
}

TEST(DxlBus, WatchdogStopsServosWhenTheLoopDies) {
  Emulator emu(emu_options({1, 2}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  for (std::uint8_t id : {1, 2}) {
    ASSERT_TRUE(bus.write(id, "Operating Mode", xh430::kVelocityMode).ok());
    ASSERT_TRUE(bus.write(id, "Torque Enable", 1).ok());
    ASSERT_TRUE(bus.write(id, "Goal Velocity", 100).ok());
    ASSERT_TRUE(bus.write(id, "Bus Watchdog", 5).ok());  // 100 ms
  }
  SyncWriteGroup goal(xh430::kGoalVelocity, 4, {1, 2});
  goal.set_raw(0, 100);
  goal.set_raw(1, 100);
  for (int k = 0; k < 50; ++k) {  // a live loop at 100 Hz for 0.5 s keeps them running
    ASSERT_TRUE(goal.write(bus).ok());
    emu.advance(0.01);
  }
  EXPECT_FALSE(emu.state(1).watchdog_error);
  EXPECT_GT(emu.state(1).velocity_rad_s, 1.0);
  emu.advance(0.15);  // the loop stops talking
  EXPECT_TRUE(emu.state(1).watchdog_error);
  EXPECT_EQ(emu.state(1).velocity_rad_s, 0.0);
  std::int32_t wd = 0;
  ASSERT_TRUE(bus.read(2, "Bus Watchdog", &wd).ok());
  EXPECT_EQ(wd, -1);
  const BusStatus st = bus.write(2, "Goal Velocity", 10);
  EXPECT_EQ(error_code(st.error), ErrorCode::kDataRange);
  ASSERT_TRUE(bus.write(2, "Bus Watchdog", 0).ok());
  EXPECT_TRUE(bus.write(2, "Goal Velocity", 10).ok());
}

namespace {
/// A false header on the wire (noise, or a fuzzer): FF FF FD 00, ID 1, and a length field of 1024, then a few bytes
/// of its "body". A servo that believed it would wait for 1024 bytes.
const std::vector<std::uint8_t> kFalseHeader = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x00, 0x04, 0x02, 0x84, 0x00};

/// One attempt at a Ping of servo 1 (no retries): whether it was answered.
bool ping_once(Bus& bus) {
  const int retries = bus.options().retries;
  bus.set_retries(0);
  const bool ok = bus.ping(1).ok();
  bus.set_retries(retries);
  return ok;
}
}  // namespace

TEST(DxlBus, APartialPacketIsDroppedAfterThePacketTimeoutSoTheNextPingIsAnswered) {
  // Issue 16: the first valid Ping after a garbage burst was lost, because the emulator waited for the 1024 bytes a
  // false header announced. A servo drops a partial packet after a silence longer than its packet timeout
  // (EmulatorOptions::packet_timeout, 10 ms) and finds the next header. Over several bursts, each followed by a
  // pause of 5x the timeout: every first Ping is answered, and every burst was dropped by the timeout.
  Emulator emu(emu_options({1}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  ASSERT_TRUE(ping_once(bus));
  const double timeout = EmulatorOptions{}.packet_timeout;
  ASSERT_GT(timeout, 0.0);
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(bus.port().write_all(kFalseHeader.data(), kFalseHeader.size()));
    std::this_thread::sleep_for(std::chrono::duration<double>(5 * timeout));
    EXPECT_TRUE(ping_once(bus)) << "burst " << k;
  }
  EXPECT_EQ(emu.stats().rx_timeouts, 5u);

  // Without the timeout (0: never), the same burst swallows the next Ping: the behaviour this replaced.
  EmulatorOptions never = emu_options({1});
  never.packet_timeout = 0;
  Emulator old(never);
  Bus bus2;
  bus2.open(old.port_path(), bus_options());
  ASSERT_TRUE(ping_once(bus2));
  ASSERT_TRUE(bus2.port().write_all(kFalseHeader.data(), kFalseHeader.size()));
  std::this_thread::sleep_for(std::chrono::duration<double>(5 * timeout));
  EXPECT_FALSE(ping_once(bus2));
  EXPECT_EQ(old.stats().rx_timeouts, 0u);
}

TEST(DxlBus, APauseShorterThanThePacketTimeoutKeepsThePacket) {
  // The timeout drops only a packet whose bytes stopped coming: a Ping written in two pieces 20 ms apart is answered
  // by servos with a 0.2 s packet timeout (the margin is for this loaded machine: the emulator's thread sees the gap
  // between its reads, which its own scheduling can only lengthen).
  EmulatorOptions eo = emu_options({1});
  eo.packet_timeout = 0.2;
  Emulator emu(eo);
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  std::vector<std::uint8_t> ping;
  encode_ping(ping, 1);
  for (std::size_t cut : {std::size_t{3}, std::size_t{7}, ping.size() - 1}) {
    bus.port().flush_input();
    ASSERT_TRUE(bus.port().write_all(ping.data(), cut));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_TRUE(bus.port().write_all(ping.data() + cut, ping.size() - cut));
    Parser parser;
    Packet reply;
    std::uint8_t buf[64];
    const double until = snakecpp::dynamixel::detail::monotonic_s() + 1.0;
    bool got = false;
    while (!got && snakecpp::dynamixel::detail::monotonic_s() < until) {
      const std::size_t n = bus.port().read_some(buf, sizeof buf, 0.05);
      parser.push(buf, n);
      got = parser.next(reply);
    }
    ASSERT_TRUE(got) << "cut after byte " << cut;
    EXPECT_EQ(reply.id, 1);
    EXPECT_EQ(reply.instruction, static_cast<std::uint8_t>(Instruction::kStatus));
  }
  EXPECT_EQ(emu.stats().rx_timeouts, 0u);
}

TEST(DxlBus, WrongBaudRateGetsNoAnswer) {
  Emulator emu(emu_options({1}));
  Bus bus;
  BusOptions bo = bus_options(57600);
  bo.retries = 0;
  bus.open(emu.port_path(), bo);
  EXPECT_EQ(bus.ping(1).fault, Fault::kTimeout);
  bus.port().set_baud(kBaud);
  EXPECT_TRUE(bus.ping(1).ok());
}

TEST(DxlBus, RealTimeEmulatorMovesWithTheWallClock) {
  Emulator emu(emu_options({1}, /*virtual_time=*/false));
  EXPECT_THROW(emu.advance(0.1), std::logic_error);
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  ASSERT_TRUE(bus.write(1, "Operating Mode", xh430::kVelocityMode).ok());
  ASSERT_TRUE(bus.write(1, "Torque Enable", 1).ok());
  ASSERT_TRUE(bus.write(1, "Goal Velocity", 100).ok());
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::int32_t p = 0;
  ASSERT_TRUE(bus.read(1, "Present Position", &p).ok());
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = 100 * 0.229 * 4096 / 60;  // pulses/s
  EXPECT_GT(p - 2048, rate * 0.15);
  EXPECT_LT(p - 2048, rate * (dt + 0.05));
}

TEST(DxlBus, OneSyncWriteCarriesVelocityAndPositionThroughIndirectData) {
  Emulator emu(emu_options({1, 2, 3, 4}));
  Bus bus;
  bus.open(emu.port_path(), bus_options());
  for (std::uint8_t id : {1, 2, 3, 4}) {  // odd: yaw (velocity), even: pitch (position)
    const bool yaw = id % 2;
    ASSERT_TRUE(bus.write(id, "Operating Mode", yaw ? xh430::kVelocityMode : xh430::kPositionMode).ok());
    ASSERT_TRUE(bus.map_indirect(id, 1, yaw ? xh430::kGoalVelocity : xh430::kGoalPosition, 4).ok());
    ASSERT_TRUE(bus.write(id, "Torque Enable", 1).ok());
  }
  EXPECT_THROW(bus.map_indirect(1, 27, xh430::kGoalVelocity, 4), std::invalid_argument);
  SyncWriteGroup goals(xh430::kIndirectData1, 4, {1, 2, 3, 4});
  goals.set_raw(0, 60);    // rad/s units of servo 1
  goals.set_raw(1, 3000);  // pulses of servo 2
  goals.set_raw(2, -60);
  goals.set_raw(3, 1000);
  ASSERT_TRUE(goals.write(bus).ok());
  emu.advance(1.0);
  EXPECT_EQ(emu.state(1).goal_velocity, 60);
  EXPECT_EQ(emu.state(3).goal_velocity, -60);
  EXPECT_EQ(emu.state(2).present_position, 3000);
  EXPECT_EQ(emu.state(4).present_position, 1000);
  EXPECT_EQ(emu.state(1).present_velocity, 60);
  // The target's limit still applies: 500 is beyond Velocity Limit, so servo 1 keeps its goal.
  goals.set_raw(0, 500);
  ASSERT_TRUE(goals.write(bus).ok());
  emu.advance(0.01);
  EXPECT_EQ(emu.state(1).goal_velocity, 60);
}

TEST(DxlSerial, NonStandardRateAndTimeouts) {
  // 4.5 Mbps has no Bxxx constant: it goes through termios2 / BOTHER; the pty records the exact rate.
  EmulatorOptions eo = emu_options({1});
  eo.baud = 4500000;
  Emulator emu(eo);
  Bus bus;
  bus.open(emu.port_path(), bus_options(4500000));
  EXPECT_EQ(detail::get_baud(bus.port().fd()), 4500000);
  EXPECT_TRUE(bus.ping(1).ok());
  bus.port().set_baud(1234567);  // any rate the driver accepts
  EXPECT_EQ(detail::get_baud(bus.port().fd()), 1234567);
  EXPECT_EQ(bus.ping(1).fault, Fault::kTimeout);  // the servos are at 4.5 Mbps
  EXPECT_FALSE(bus.port().low_latency());         // a pty has no ASYNC_LOW_LATENCY
  EXPECT_EQ(bus.port().latency_timer_ms(), -1);   // nor a USB latency timer
  bus.port().set_baud(1000000);
  bus.port().set_latency_allowance_s(0.002);
  EXPECT_DOUBLE_EQ(bus.port().timeout_for(100, 0.001), 100 * 10 / 1e6 + 0.001 + 0.002);
  SerialPort bad;
  SerialOptions so;
  so.baud = 5000000;
  EXPECT_THROW(bad.open(emu.port_path(), so), std::invalid_argument);
  so.baud = 57600;
  EXPECT_THROW(bad.open("/dev/does-not-exist", so), std::system_error);
}

namespace {
/// A pseudo-terminal whose master side nobody reads until drain(): what a servo bus looks like when its reader
/// stalls (the emulator stopped, an adapter that stopped sending).
struct UnreadPty {
  int master = -1;
  std::string slave;
  UnreadPty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (master >= 0 && ::grantpt(master) == 0 && ::unlockpt(master) == 0) slave = ::ptsname(master);
  }
  ~UnreadPty() {
    if (master >= 0) ::close(master);
  }
  std::size_t drain() {
    std::uint8_t buf[4096];
    std::size_t total = 0;
    ssize_t r;
    while ((r = ::read(master, buf, sizeof buf)) > 0) total += static_cast<std::size_t>(r);
    return total;
  }
};
/// Writes 1 KiB blocks through `port` until a write reports the stall; returns the blocks written whole.
int fill_until_stalled(SerialPort& port, int max_blocks = 4096) {
  const std::vector<std::uint8_t> block(1024, 0x55);
  for (int k = 0; k < max_blocks; ++k)
    if (!port.write_all(block.data(), block.size())) return k;
  return -1;
}
}  // namespace

TEST(SerialPort, AWriteToAStalledLineEndsAfterItsWireTimeAndTheAllowance) {
  // Issue 16's note: a write used to wait for as long as the output buffer stayed full, so a stalled bus could hold
  // the safe stop past its 2 s bound. Now a write gives up after timeout_for(n), and says so.
  UnreadPty pty;
  ASSERT_FALSE(pty.slave.empty());
  SerialPort port;
  port.open(pty.slave, {kBaud, 0.004, false});
  const int blocks = fill_until_stalled(port);
  ASSERT_GT(blocks, 0) << "the pseudo-terminal took no whole block, or never filled";
  const std::vector<std::uint8_t> block(1024, 0x55);
  const double bound = port.timeout_for(block.size());
  for (int k = 0; k < 3; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(port.write_all(block.data(), block.size()));
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(took, bound - 1e-3);
    EXPECT_LT(took, bound + 0.05);  // a poll slice of 10 ms, and scheduling
  }
  // Once the line drains again, writes go through.
  EXPECT_GE(pty.drain(), static_cast<std::size_t>(blocks) * block.size());
  EXPECT_TRUE(port.write_all(block.data(), block.size()));
}

TEST(DxlBus, AStalledLineIsATimeoutPerAttemptNotAHang) {
  UnreadPty pty;
  ASSERT_FALSE(pty.slave.empty());
  SerialPort filler;  // a second opening of the same line fills its output buffer
  filler.open(pty.slave, {kBaud, 0.004, false});
  ASSERT_GT(fill_until_stalled(filler), 0);
  BusOptions o = bus_options();
  o.serial.latency_allowance_s = 0.004;
  o.serial.low_latency = false;
  Bus bus;
  bus.open(pty.slave, o);
  const auto t0 = std::chrono::steady_clock::now();
  const BusStatus st = bus.ping(1);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(st.fault, Fault::kTimeout) << st.message();
  EXPECT_EQ(st.attempts, o.retries + 1);
  EXPECT_EQ(bus.stats().timeouts, static_cast<std::size_t>(o.retries + 1));
  EXPECT_LT(took, (o.retries + 1) * (bus.port().timeout_for(14) + 0.02));
}
