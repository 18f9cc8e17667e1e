#pragma once
/// \file calib/error.hpp
/// CalibrationError, the one way the fit says "these inputs cannot support a calibration", and the number format
/// of its messages.
///
/// Tutorial
/// --------
///     try {
///       auto result = snakecpp::calib::run_calibration(cfg, "take.csv", "joints.csv");
///     } catch (const snakecpp::calib::CalibrationError& e) {  // no time overlap, too few frames, rank deficiency
///       std::cerr << e.what() << "\n";                         // says what to change
///     }
///
/// It derives from std::invalid_argument like ConfigError and CsvError, so that snake-calibrate (exit 2) and the
/// Python bindings (ValueError) treat bad data and a bad file alike: the user's input, not a program fault.
/// detail::fmt prints the numbers of these messages (time ranges, bounds) with 6 significant digits.
#include <sstream>
#include <stdexcept>
#include <string>

namespace snakecpp::calib {

/// The calibration cannot run (too few frames, no overlap, rank deficiency); the message says why.
struct CalibrationError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

namespace detail {

inline std::string fmt(double v, int prec = 6) {
  std::ostringstream s;
  s.precision(prec);
  s << v;
  return s.str();
}

}  // namespace detail

}  // namespace snakecpp::calib
