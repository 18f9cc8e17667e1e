#pragma once
/// \file bus_options.hpp
/// What a Bus must be told about the servos it cannot find out by itself (BusOptions), and what it counts
/// (BusStats). Both are plain structs so that a configuration file can fill the one and a log can print the
/// other without knowing the driver.
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     BusOptions opt;
///     opt.serial.baud = 4000000;                 // the servos' Baud Rate (8 = 4 Mbps)
///     opt.serial.latency_allowance_s = 0.002;    // USB adapter with a 1 ms latency timer
///     opt.retries = 2;                           // a dropped reply costs two more tries, not the cycle
///     opt.return_delay_s = 0.0;                  // the servos' Return Delay Time (9) is 0
///     bus.open("/dev/ttyUSB0", opt);
///     ...
///     const BusStats before = bus.stats();       // counters only grow: diff two snapshots per interval
///     ...
///     std::size_t lost = bus.stats().timeouts - before.timeouts;
///
/// \warning The driver waits for a status packet whenever Protocol 2.0 says one comes. Servos whose Status
/// Return Level (68) is below 2 do not answer writes (below 1: not reads either); tell the driver with
/// `status_return_level`, or every write waits for its whole timeout and then fails.
#include <cstddef>

#include "snakecpp/dynamixel/packet.hpp"
#include "snakecpp/dynamixel/serial_port.hpp"

namespace snakecpp::dynamixel {

/// Settings of a Bus.
struct BusOptions {
  SerialOptions serial;            ///< port settings (baud, latency allowance, low-latency flag)
  int retries = 2;                 ///< extra attempts after a transient fault (0 = none)
  double return_delay_s = 0.0;     ///< servos' Return Delay Time in s, added per reply to timeouts
  int status_return_level = 2;     ///< servos' Status Return Level: 2 all, 1 reads only, 0 ping only
  std::size_t max_length = kDefaultMaxLength;  ///< largest length field accepted
};

/// Counters of a Bus.
struct BusStats {
  std::size_t transactions = 0;  ///< calls that sent something
  std::size_t retries = 0;       ///< extra transmissions
  std::size_t timeouts = 0;      ///< attempts that ended in timeout
  std::size_t corrupt = 0;       ///< attempts that ended in a corrupt reply
  std::size_t servo_errors = 0;  ///< status packets with an error number
  std::size_t stale = 0;         ///< valid status packets ignored (other ID, wrong size)
  std::size_t port_errors = 0;   ///< calls that ended in an I/O error of the port (Fault::kPort)
};

}  // namespace snakecpp::dynamixel
