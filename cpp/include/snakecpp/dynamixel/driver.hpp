#pragma once
/// \file dynamixel/driver.hpp
/// The master side of a Dynamixel Protocol 2.0 bus: `Bus` sends instructions over a SerialPort, waits for
/// status packets with timeouts from the baud rate, retries transient faults a bounded number of times, and
/// reports every outcome as a BusStatus that names the servo and the fault. SyncReadGroup / SyncWriteGroup
/// are the per-cycle reads and writes of a control loop (no allocation after construction).
///
/// This header only gathers the driver's parts, so that one include gives a program all of it:
///   bus_status.hpp (Fault, BusStatus, PingInfo), bus_options.hpp (BusOptions, BusStats), bus.hpp (Bus),
///   sync_read_group.hpp (SyncReadGroup), sync_write_group.hpp (SyncWriteGroup).
///
/// Tutorial (the control loop's start-up and cycle)
/// ------------------------------------------------
///     using namespace snakecpp::dynamixel;
///     Bus bus;
///     BusOptions opt;  opt.serial.baud = 4000000;  opt.serial.latency_allowance_s = 0.002;
///     bus.open("/dev/ttyUSB0", opt);                        // or the pty path of an Emulator
///     PingInfo info;
///     for (int id = 1; id <= 17; ++id) {
///       BusStatus st = bus.ping(id, &info);
///       if (!st.ok()) throw std::runtime_error(st.message());           // "servo 5: no status packet ..."
///       if (info.model_number != xh430::kModelNumber) ...              // refuse to start
///       bus.write(id, "Torque Enable", 0);                              // EEPROM is locked while torque is on
///       bus.write(id, "Operating Mode", xh430::kVelocityMode);
///       bus.write(id, "Bus Watchdog", 5);                               // 100 ms: a dead loop stops the robot
///       bus.write(id, "Torque Enable", 1);
///     }
///     SyncReadGroup state(xh430::kPresentVelocity, 8, ids);  // Present Velocity (128) + Present Position (132)
///     SyncWriteGroup goal(xh430::kGoalVelocity, 4, ids);
///     const Item& pp = xh430::item("Present Position");   // look up once (item() builds strings)
///     const Item& gv = xh430::item("Goal Velocity");
///     // each cycle (no allocation):
///     BusStatus st = state.read(bus);                      // Fast Sync Read, falls back to Sync Read
///     double q = xh430::position_to_rad(state.value(i, pp));
///     goal.set(i, gv, xh430::rad_s_to_velocity(u));        // range-checked against the item
///     st = goal.write(bus);                                // one Sync Write, no reply
///
/// Faults. Timeout (no status packet in time) and Corrupt (bytes arrived but no valid packet: CRC mismatch,
/// garbage) are transient and retried, and so is a servo's CRC Error; the other servo errors (Access, Data
/// Range, ...) are answers and are not retried. An alert bit (hardware error) does not fail the call:
/// `st.ok()` stays true and `st.alert()` tells; read Hardware Error Status (70) and reboot the servo.
///
/// \warning Protocol 2.0 has no sequence numbers: a reply that arrives after its timeout is indistinguishable
/// from the reply to a repeated identical request. The driver flushes input before every attempt and
/// ignores status packets from other IDs or of the wrong size, but a very late reply to the same request
/// type can be taken for the new one (its data are one request old).
/// \warning Replies to broadcast writes, Sync Write, Bulk Write and Action never come; with Status Return
/// Level < 2 on the servos, set BusOptions::status_return_level so the driver does not wait for them.

#include "snakecpp/dynamixel/bus.hpp"
#include "snakecpp/dynamixel/bus_options.hpp"
#include "snakecpp/dynamixel/bus_status.hpp"
#include "snakecpp/dynamixel/sync_read_group.hpp"
#include "snakecpp/dynamixel/sync_write_group.hpp"
