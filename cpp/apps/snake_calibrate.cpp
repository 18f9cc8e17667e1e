// snake-calibrate: fit link length, yaw joint zero offsets and the rigid bodies' poses from a Motive take.
//
//   snake-calibrate --config robot.toml --mocap take.csv --joints joints.csv --out calib.toml
//                   [--residuals residuals.csv] [--quiet] [--force]
//
// Writes the [calibration] table to --out (a config can `include` it) and, with --residuals, the raw residuals
// before and after the fit per sample (t, initial x/y/yaw, final x/y/yaw) for plotting. The flags, the files, the
// report and the exit status are calib/cli.hpp's, which `snakecpp calibrate` runs too (it adds the residual
// plot): 0 on success, 2 on bad arguments, bad input or a fit the data cannot support (the message names the
// problem), 3 when the fit ran but its residuals reject it (reduced chi^2 above [calibration] max_reduced_chi2:
// --out is not written, the message says what probably went wrong; --force writes it anyway, still exit 3), 1 on
// anything else.
#include <iostream>
#include <string>
#include <vector>

#include "snakecpp/calib/calibration.hpp"
#include "snakecpp/calib/cli.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  snakecpp::calib::CliOptions options;
  if (const int rc = snakecpp::calib::parse_cli(args, options, std::cout, std::cerr, "snake-calibrate"); rc >= 0)
    return rc;
  return snakecpp::calib::run_cli(options, "snake-calibrate", std::cout, std::cerr);
}
