#pragma once
/// \file bringup/bringup_error.hpp
/// How a bring-up step of `snake-bringup` fails: BringupError carries the message (naming the servo, the argument
/// and the allowed range) and the exit status the program ends with, so every subcommand maps its refusals and bus
/// faults to the same codes (docs/cli.md, "snake-bringup").
///
/// Tutorial
/// --------
///     using namespace snakecpp::bringup;
///     try {
///       set_servo_id(bus, 1, 2);                           // refuses: servo 2 already answers
///     } catch (const BringupError& e) {
///       std::cerr << "snake-bringup: error: " << e.what() << "\n";
///       return exit_status(e.exit);                        // 3: refused, nothing was written
///     }
#include <stdexcept>
#include <string>

namespace snakecpp::bringup {

/// Why `snake-bringup` ends. The numbers are its exit statuses (docs/cli.md).
enum class BringupExit : int {
  kDone = 0,          ///< the subcommand did what it was asked (a jog stopped by key, limit or --duration too)
  kInternal = 1,      ///< an unexpected exception (a bug)
  kUsage = 2,         ///< a bad argument or config: nothing was sent to the bus
  kRefused = 3,       ///< a check before any write failed (no such servo, duplicate ID, unknown model, speed limit)
  kBusFault = 4,      ///< a write was not acknowledged, a verification failed, or a read failed while running
  kNothingFound = 5,  ///< scan: no servo answered at any rate tried
  kNoStream = 6,      ///< record: the NatNet stream did not start (no server, no such rigid body, no frame)
  kSigint = 130,      ///< SIGINT (after the stop)
  kSigterm = 143,     ///< SIGTERM (after the stop)
};

/// The exit status of `why`.
constexpr int exit_status(BringupExit why) { return static_cast<int>(why); }

/// A refused or failed bring-up step; what() names the servo, the argument and the allowed range.
struct BringupError : std::runtime_error {
  BringupError(BringupExit why, const std::string& what) : std::runtime_error(what), exit(why) {}
  BringupExit exit;  ///< the exit status it maps to
};

}  // namespace snakecpp::bringup
