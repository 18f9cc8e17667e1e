#pragma once
/// \file firmware/emulated_chain.hpp
/// The emulated robot that `snake-controller --emulate` and the firmware tests run on: the servo emulator set up
/// from `[bus]`, with the chain in the shape a user switches the robot on in.
///
/// Tutorial
/// --------
///     const JointMap map(cfg.robot.n, cfg.bus);
///     const dynamixel::EmulatorOptions eo = emulator_options(cfg.bus, /*virtual_time=*/true);
///     dynamixel::Emulator emu(eo);
///     place_start_shape(emu, map, cfg.initial.phi, eo.ids);   // yaw joints at [initial] phi, pitch joints straight
///     dynamixel::Bus bus;
///     bus.open(emu.port_path(), bus_options(cfg.bus));
///
/// One place for both, so that what the tests check is the chain that the binary emulates.
#include <algorithm>
#include <vector>

#include "snakecpp/dynamixel/emulator.hpp"
#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/firmware/joint_map.hpp"

namespace snakecpp::firmware {

/// Emulator options for the chain `[bus]` describes: its servo IDs, its baud rate and the outputs' acceleration
/// limit (`[bus] emulator_acceleration`), on the emulator's virtual clock or on real time. Faults and other
/// models are the caller's to add.
inline dynamixel::EmulatorOptions emulator_options(const BusConfig& bus, bool virtual_time) {
  dynamixel::EmulatorOptions eo;
  eo.ids.assign(bus.ids.begin(), bus.ids.end());
  eo.baud = bus.baud;
  eo.virtual_time = virtual_time;
  eo.max_acceleration_rad_s2 = bus.emulator_acceleration;
  return eo;
}

/// Puts the emulated chain in the start shape: yaw joint i at phi[i], every pitch joint straight (0). Servos that
/// `emulated` does not list are left out: a test of a missing servo emulates fewer than the map names.
inline void place_start_shape(dynamixel::Emulator& emu, const JointMap& map, const std::vector<double>& phi,
                              const std::vector<int>& emulated) {
  const auto place = [&](int joint, double angle) {
    const int id = map.id(joint);
    if (std::find(emulated.begin(), emulated.end(), id) != emulated.end())
      emu.set_position(id, map.servo_angle(joint, angle));
  };
  const int n = static_cast<int>(phi.size());
  for (int i = 0; i < n; ++i) place(JointMap::yaw_index(i), phi[static_cast<std::size_t>(i)]);
  for (int i = 0; i + 1 < n; ++i) place(JointMap::pitch_index(i), 0.0);
}

}  // namespace snakecpp::firmware
