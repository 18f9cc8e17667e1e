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
/// problem), or an output that could not be written (each is written whole or not at all); 3 the fit ran but its residuals reject it (reduced chi^2 above [calibration] max_reduced_chi2: --out
/// is not written unless --force, which writes it with a warning line and still exits 3); 1 anything else.
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "snakecpp/calib/fit.hpp"
#include "snakecpp/calib/result_toml.hpp"
#include "snakecpp/io/atomic_file.hpp"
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

namespace detail {
/// "--name METAVAR" (or "--name" for a switch): how the usage line and the help lines show a flag.
inline std::string flag_head(const CliFlag& f) {
  std::string head = f.name;
  if (f.metavar) head += std::string(" ") + f.metavar;
  return head;
}

/// The field of `o` that the value flag `name` sets; nullptr for a switch or an unknown name. The one map from
/// flag names to fields, used for parsing and for the required-flag check.
inline std::string* value_field(CliOptions& o, const std::string& name) {
  if (name == "--config") return &o.config;
  if (name == "--mocap") return &o.mocap;
  if (name == "--joints") return &o.joints;
  if (name == "--out") return &o.out;
  if (name == "--residuals") return &o.residuals;
  return nullptr;
}
}  // namespace detail

/// The usage line and one line per flag, as `program --help` prints them.
inline void cli_usage(std::ostream& out, const std::string& program) {
  out << "usage: " << program;
  std::size_t width = 0;
  for (const auto& f : cli_flags()) {
    const std::string head = detail::flag_head(f);
    out << " " << (f.required ? head : "[" + head + "]");
    width = std::max(width, head.size());
  }
  out << "\n\nFit link length, yaw joint zero offsets and the head/tail rigid body poses from an OptiTrack Motive "
         "take and a joint log (docs/calibration.md).\n\n";
  for (const auto& f : cli_flags()) {
    const std::string head = detail::flag_head(f);
    out << "  " << head << std::string(width - head.size() + 2, ' ') << f.help << "\n";
  }
  out << "\nExit status: 0 ok; 2 bad input or an output not written (named); 3 the residuals reject the fit "
         "(CALIB.toml not written without --force); 1 anything else.\n\nexample:\n  "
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
    std::string* dst = detail::value_field(o, a);
    if (!dst) return fail("unknown argument " + a);
    if (i + 1 >= args.size()) return fail(a + " needs a value");
    *dst = args[++i];
  }
  for (const auto& f : cli_flags()) {
    const std::string* v = detail::value_field(o, f.name);  // every required flag takes a value (CalibCli test)
    if (f.required && v && v->empty()) return fail(std::string(f.name) + " is required");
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
  // Each file is written whole or not at all (io/atomic_file.hpp): a short CALIB.toml on a full disk would load
  // as a config include without complaint, with parameters missing.
  auto cannot_write = [&](const io::AtomicFile& f) {
    err << program << ": error: " << f.error() << "\n";
    return 2;
  };
  if (!r.rejected || o.force) {
    std::ostringstream text;
    write_calibration_toml(text, r, program + " --mocap " + o.mocap + " --joints " + o.joints);
    io::AtomicFile f(o.out);
    f.write(text.str());
    if (!f.commit()) return cannot_write(f);
  }
  if (!o.residuals.empty()) {
    std::ostringstream text;
    text << "t,initial_x,initial_y,initial_yaw,final_x,final_y,final_yaw\n";
    text.precision(10);
    for (int k = 0; k < r.residual_final.rows(); ++k)
      text << r.t[k] << "," << r.residual_initial(k, 0) << "," << r.residual_initial(k, 1) << ","
           << r.residual_initial(k, 2) << "," << r.residual_final(k, 0) << "," << r.residual_final(k, 1) << ","
           << r.residual_final(k, 2) << "\n";
    io::AtomicFile f(o.residuals);
    f.write(text.str());
    if (!f.commit()) return cannot_write(f);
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
