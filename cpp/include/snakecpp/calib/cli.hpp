#pragma once
/// \file calib/cli.hpp
/// The calibration's command line, once for both entry points: `snake-calibrate` (cpp/apps/snake_calibrate.cpp)
/// parses argv with it, and `snakecpp calibrate` (python/snakecpp/calibrate.py) builds its argparse parser from
/// cli_flags() and runs run_cli() through snakecpp._core.calib. So the two take the same flags, with the same
/// names, meanings and defaults, write the same files and print the same report, and the exit status is decided
/// in one place. The Python command adds only what C++ cannot do here: the residual plot (--plot, --no-plot).
///
/// Tutorial
/// --------
///     snakecpp::calib::CliOptions o;                      // or fill it in directly
///     const std::vector<std::string> args(argv + 1, argv + argc);
///     if (int rc = snakecpp::calib::parse_cli(args, o, std::cout, std::cerr, "snake-calibrate"); rc >= 0)
///       return rc;                                          // --help (0) or a bad command line (2)
///     return snakecpp::calib::run_cli(o, "snake-calibrate", std::cout, std::cerr);
///
/// Exit status of run_cli: 0 success; 2 bad input, or data that cannot support the fit (the message names the
/// problem); 3 the fit ran but its residuals reject it (reduced chi^2 above [calibration] max_reduced_chi2: --out
/// is not written unless --force, which writes it with a warning line and still exits 3); 1 anything else.
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "snakecpp/calib/fit.hpp"
#include "snakecpp/calib/result_toml.hpp"
#include "snakecpp/io/config/config.hpp"

namespace snakecpp::calib {

/// One flag of the calibration's command line.
struct CliFlag {
  const char* name;     ///< "--config"
  const char* metavar;  ///< "ROBOT.toml"; nullptr for a switch (no value)
  bool required;        ///< must be given
  const char* help;     ///< one line, with the default where there is one
};

/// Every flag, in the order of the usage line. The help texts are what both --help outputs print.
inline const std::vector<CliFlag>& cli_flags() {
  static const std::vector<CliFlag> flags = {
      {"--config", "ROBOT.toml", true, "robot TOML config ([robot], [mocap], [calibration])"},
      {"--mocap", "TAKE.csv", true, "Motive CSV export of the take"},
      {"--joints", "JOINTS.csv", true, "joint log CSV (t, joint_1..joint_{2n-1}) or our log.csv"},
      {"--out", "CALIB.toml", true, "output TOML with the [calibration] table"},
      {"--residuals", "RESIDUALS.csv", false,
       "also write the residuals before and after the fit per sample (t, initial_x, initial_y, initial_yaw, "
       "final_x, final_y, final_yaw) [m, rad]; default: none"},
      {"--quiet", nullptr, false, "print nothing on success (warnings and errors still go to stderr)"},
      {"--force", nullptr, false,
       "write CALIB.toml even when the residuals reject the fit (reduced chi^2 above [calibration] "
       "max_reduced_chi2; exit 3 all the same)"},
  };
  return flags;
}

/// The parsed command line.
struct CliOptions {
  std::string config, mocap, joints, out;  ///< the required paths
  std::string residuals;                   ///< "" = do not write the residuals
  bool quiet = false;                      ///< --quiet
  bool force = false;                      ///< --force
};

/// The usage line and one line per flag, as `program --help` prints them.
inline void cli_usage(std::ostream& out, const std::string& program) {
  out << "usage: " << program;
  std::size_t width = 0;
  for (const auto& f : cli_flags()) {
    std::string item = f.name;
    if (f.metavar) item += std::string(" ") + f.metavar;
    out << " " << (f.required ? item : "[" + item + "]");
    std::string head = f.name;
    if (f.metavar) head += std::string(" ") + f.metavar;
    width = std::max(width, head.size());
  }
  out << "\n\nFit link length, yaw joint zero offsets and the head/tail rigid body poses from an OptiTrack Motive "
         "take and a joint log (docs/calibration.md).\n\n";
  for (const auto& f : cli_flags()) {
    std::string head = f.name;
    if (f.metavar) head += std::string(" ") + f.metavar;
    out << "  " << head << std::string(width - head.size() + 2, ' ') << f.help << "\n";
  }
  out << "\nExit status: 0 ok; 2 bad input (named); 3 the residuals reject the fit (CALIB.toml not written without "
         "--force); 1 anything else.\n\nexample:\n  "
      << program << " --config robot.toml --mocap take.csv --joints joints.csv --out calib.toml --residuals r.csv\n";
}

/// Parses the arguments (without the program name) into `o`. Returns -1 when the caller should go on, 0 after
/// printing the help to `out` (-h, --help), 2 after printing an error and the usage to `err`.
inline int parse_cli(const std::vector<std::string>& args, CliOptions& o, std::ostream& out, std::ostream& err,
                     const std::string& program) {
  auto fail = [&](const std::string& what) {
    err << program << ": error: " << what << "\n";
    cli_usage(err, program);
    return 2;
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      cli_usage(out, program);
      return 0;
    }
    if (a == "--quiet") { o.quiet = true; continue; }
    if (a == "--force") { o.force = true; continue; }
    std::string* dst = a == "--config"      ? &o.config
                       : a == "--mocap"     ? &o.mocap
                       : a == "--joints"    ? &o.joints
                       : a == "--out"       ? &o.out
                       : a == "--residuals" ? &o.residuals
                                            : nullptr;
    if (!dst) return fail("unknown argument " + a);
    if (i + 1 >= args.size()) return fail(a + " needs a value");
    *dst = args[++i];
  }
  for (const auto& f : cli_flags()) {
    if (!f.required) continue;
    const std::string name = f.name;
    const std::string& v = name == "--config" ? o.config : name == "--mocap" ? o.mocap : name == "--joints" ? o.joints : o.out;
    if (v.empty()) return fail(name + " is required");
  }
  return -1;
}

namespace detail {
/// printf into a std::string (the report's numbers are formatted as the program always printed them).
inline std::string format(const char* fmt, ...) {
  va_list a;
  va_start(a, fmt);
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, a);
  va_end(a);
  return buf;
}
}  // namespace detail

/// Runs the calibration of `o`: the fit, --out (not written when the residuals reject the fit, unless --force),
/// --residuals, the report on `out` (nothing on success with --quiet) and warnings and errors on `err`, each line
/// prefixed with `program`. Returns the exit status (file comment above); the result goes to `*result` when the
/// fit ran (also when it was rejected), so that a caller can draw it.
inline int run_cli(const CliOptions& o, const std::string& program, std::ostream& out, std::ostream& err,
                   CalibrationResult* result = nullptr) {
  CalibrationResult r;
  try {
    const auto cfg = config::load_file(o.config);
    r = run_calibration(cfg, o.mocap, o.joints);
  } catch (const std::invalid_argument& e) {  // ConfigError, CsvError, CalibrationError
    err << program << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << program << ": error: " << e.what() << "\n";
    return 1;
  }
  if (result) *result = r;
  // A fit the residuals reject writes no parameters unless asked to: a config that includes them would carry
  // the error into every later run.
  if (!r.rejected || o.force) {
    std::ofstream f(o.out);
    if (!f) {
      err << program << ": error: cannot write " << o.out << "\n";
      return 2;
    }
    write_calibration_toml(f, r, program + " --mocap " + o.mocap + " --joints " + o.joints);
  }
  if (!o.residuals.empty()) {
    std::ofstream f(o.residuals);
    if (!f) {
      err << program << ": error: cannot write " << o.residuals << "\n";
      return 2;
    }
    f << "t,initial_x,initial_y,initial_yaw,final_x,final_y,final_yaw\n";
    f.precision(10);
    for (int k = 0; k < r.residual_final.rows(); ++k)
      f << r.t[k] << "," << r.residual_initial(k, 0) << "," << r.residual_initial(k, 1) << ","
        << r.residual_initial(k, 2) << "," << r.residual_final(k, 0) << "," << r.residual_final(k, 1) << ","
        << r.residual_final(k, 2) << "\n";
  }
  for (const auto& w : r.warnings) err << program << ": warning: " << w << "\n";
  using detail::format;
  const double deg = 180 / M_PI;
  if (!o.quiet || r.rejected) {
    out << format("%s: %d frames used, %d dropped; residual RMS %.3f mm / %.3f deg (initial %.3f mm / %.3f deg); "
                  "reduced chi^2 %.3f\n",
                  program.c_str(), r.frames_used, r.frames_dropped, r.rms_position * 1e3, r.rms_yaw * deg,
                  r.rms_position_initial * 1e3, r.rms_yaw_initial * deg, r.reduced_chi2);
    out << format("  input rows dropped: take %d with inf / nan cells, %d short; joint log %d skipped (blank or "
                  "non-finite yaw reading; %d short)\n",
                  r.input.mocap_nonfinite_rows, r.input.mocap_short_rows, r.input.joint_skipped_rows,
                  r.input.joint_short_rows);
    out << format("  link_length = %.6f +- %.6f m\n", r.estimate.link_length, r.link_length_sigma);
    for (int i = 0; i < r.n; ++i)
      out << format("  yaw_offsets[%d] = %+.4f +- %.4f deg\n", i, r.estimate.yaw_offsets[i] * deg,
                    r.yaw_offsets_sigma[i] * deg);
    for (int b = 0; b < 2; ++b) {
      const auto& v = b == 0 ? r.estimate.head_body : r.estimate.tail_body;
      const auto& s = b == 0 ? r.head_body_sigma : r.tail_body_sigma;
      out << format("  %s = (%+.2f +- %.2f mm, %+.2f +- %.2f mm, %+.3f +- %.3f deg)\n",
                    b == 0 ? "head_body" : "tail_body", v(0) * 1e3, s(0) * 1e3, v(1) * 1e3, s(1) * 1e3, v(2) * deg,
                    s(2) * deg);
    }
    out << "  held (gauge included):";
    for (std::size_t i = 0; i < r.held.size(); ++i) out << (i ? ", " : " ") << r.held[i];
    out << "\n";
  }
  if (r.rejected) {
    err << program << ": error: the residuals reject the fit: " << r.rejection << ".\n";
    if (o.force) err << program << ": --force: wrote " << o.out << " all the same\n";
    else err << program << ": " << o.out << " not written (--force writes it all the same)\n";
    return 3;
  }
  if (!o.quiet) {
    out << "  wrote " << o.out;
    if (!o.residuals.empty()) out << " and " << o.residuals;
    out << "\n";
  }
  return 0;
}

}  // namespace snakecpp::calib
