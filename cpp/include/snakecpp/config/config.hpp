#pragma once
/// \file config/config.hpp
/// The experiment configuration: one TOML file drives `snakecpp simulate`, `snake-controller` and the calibration.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("examples/tracking.toml");   // throws ConfigError naming the key
///     cfg.robot.n; cfg.control.Kp; cfg.target.times; ...
///
/// Sections and their defaults (the paper's values, Section V) are listed in the README ("Configuration").
/// The core parses [robot], [control], [modes], [initial], [target] and [sim]; the parts that own [bus], [mocap],
/// [object], [engine], [calibration] and [spatial] parse those from `Config::document` with their own TableReader, so each
/// part checks its own keys. Any other top-level table or key is an error.
///
/// `include = ["calib.toml"]` at the top level merges the named files first (paths relative to the including
/// file); keys of the including file override theirs.
///
/// \warning [initial] phi has no default for n != 9: a straight robot is in singular configuration I.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "snakecpp/angles.hpp"
#include "snakecpp/config/table_reader.hpp"
#include "snakecpp/types.hpp"

namespace snakecpp::config {

/// [robot]: the mechanism.
struct Robot {
  int n = 9;                             ///< number of wheels (= yaw joints), 4..kMaxWheels
  double link_length = 0.0685;           ///< link length l [m]
  double joint_limit = kPi<double> / 2;  ///< yaw joint limit phi_lim [rad]
};

/// [control]: the controller of eqs. (9)-(20) and the mode selection of eqs. (17)-(19).
struct Control {
  int wheel = -1;                                  ///< wheel of the second control point (0-based; -1: the tail)
  std::vector<double> Kp = std::vector<double>(6, 4.0);  ///< diagonal of K_p (6 values; a number means K_p = k I_6)
  double kv = 2.0;                                 ///< redundancy gain k_v
  std::vector<double> ku = {0.6, 0.8, 0.0};        ///< k_{u,1..3} of eq. (12)
  std::vector<double> km = {0.0, 1.0};             ///< k_{m,1..2} of eq. (17)
  double c_phi = kPi<double> / 4;                  ///< c_phi of eq. (13) [rad]
  double u_lim = 4.0;                              ///< u_lim of eq. (20) [rad/s]; 0 disables the input constraint
  double dt = 0.05;                                ///< control period delta t [s]
  double t_sigma = 2.0;                            ///< mode switching period t_sigma [s]
  double horizon = 0.0;                            ///< prediction horizon t_p - t_k [s]; 0 = the paper's t_p = t_k
  double predict_joint_weight = 0.0;               ///< predictive J: weight of the worst predicted joint-limit excess
  double predict_stop_weight = 0.0;                ///< predictive J: weight of the fraction of predicted stopped steps
  std::string redundancy = "gradient";             ///< "gradient" (eq. 9) or "clamped" (eq. 9 + hard joint limits)
  bool scale_redundant = false;                    ///< scale the redundant input into the headroom under u_lim
  double limit_margin = 0.05;                      ///< clamped: joints stay within joint_limit - limit_margin [rad]
  double limit_gain = 5.0;                         ///< clamped: approach rate to the limit k_lim [1/s], k_lim dt <= 1
  double predict_centre_weight = 0.0;              ///< predictive J: weight of sum phi^2 at the horizon end
  double predict_error_weight = 0.0;               ///< predictive J: weight of the largest predicted position error [m]
  bool reselect_on_stop = false;                   ///< on a stop by eq. (20), select at once among the modes not stopped
  double duration = -1;                            ///< experiment length [s]; -1: the target's last time
};

/// [modes]: conditions (ii') and (iii).
struct Modes {
  int n_g = 4;  ///< fewest grounded wheels
  int n_l = 4;  ///< fewest lifted wheels
  int n_c = 2;  ///< longest run of adjacent lifted wheels
  bool head_link_in_run = false;  ///< (iii) counts the wheel-less head link in a lifted run at the head end
};

/// [initial]: the initial state.
struct Initial {
  std::vector<double> head = {0.0, 0.0, kPi<double>};  ///< p_h(0) = (x_h, y_h, theta_h)
  std::vector<double> phi;                              ///< phi(0), n values
};

/// [target]: the target trajectory w_d(t) of the six regulated variables (p_h, p_k).
struct Target {
  std::string type = "linear";               ///< "linear" (eq. 21) or "waypoints"
  std::vector<double> w_e = {-0.4, -0.4, kPi<double> / 2, -0.8, -0.4, -kPi<double> / 2};  ///< linear: terminal w_e
  double t_end = 120.0;                      ///< linear: end time [s]
  std::vector<double> times;                 ///< waypoints: increasing times [s], > 0
  std::vector<std::vector<double>> points;   ///< waypoints: one 6-vector per time
  bool relative = false;                     ///< w_e / points are offsets from the initial w_0
};

/// [sim]: the kinematic simulator.
struct Sim {
  int substeps = 4;  ///< RK4 substeps per control period
};

/// A whole configuration: the parsed core sections and the merged TOML document for the other parts.
struct Config {
  Robot robot;              ///< [robot]
  Control control;          ///< [control]
  Modes modes;              ///< [modes]
  Initial initial;          ///< [initial]
  Target target;            ///< [target]
  Sim sim;                  ///< [sim]
  toml::table document;     ///< the merged document, for [bus], [mocap], [object], [engine], [calibration]
  std::string source;       ///< the file it came from ("" for a string)

  /// The wheel of the second control point, resolved (-1 -> n - 1).
  int wheel() const { return control.wheel < 0 ? robot.n - 1 : control.wheel; }
  /// Number of control steps of the experiment.
  int steps() const { return static_cast<int>(std::lround(duration() / control.dt)); }
  /// Experiment length [s].
  double duration() const {
    if (control.duration > 0) return control.duration;
    if (target.type == "linear") return target.t_end;
    return target.times.empty() ? 0.0 : target.times.back();
  }
};

/// The paper's phi(0) for n = 9. The paper lists 7 values, [pi/6, -pi/6, -pi/6, 0, 0, pi/6, pi/6]; we append two
/// zeros at the tail end (README, "Choices where the paper is open").
inline std::vector<double> paper_initial_phi() {
  const double a = kPi<double> / 6;
  return {a, -a, -a, 0, 0, a, a, 0, 0};
}

/// Top-level tables that the parts other than the core parse themselves.
inline const std::vector<std::string>& extension_sections() {
  static const std::vector<std::string> s = {"bus", "mocap", "object", "engine", "calibration", "spatial"};
  return s;
}

namespace detail {

inline void merge_into(toml::table& base, const toml::table& over) {
  for (const auto& [k, v] : over) {
    if (v.is_table() && base.get(k) && base.get(k)->is_table()) merge_into(*base.get(k)->as_table(), *v.as_table());
    else base.insert_or_assign(k, v);
  }
}

inline toml::table read_document(const std::string& text, const std::filesystem::path& source, int depth) {
  if (depth > 8) TableReader::fail("include nesting deeper than 8 (a cycle?)");
  toml::table doc;
  try {
    doc = source.empty() ? toml::parse(text) : toml::parse(text, source.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << "config: " << (source.empty() ? std::string("<string>") : source.string()) << ":" << e.source().begin.line
      << ":" << e.source().begin.column << ": " << e.description();
    throw ConfigError(s.str());
  }
  const toml::node* inc = doc.get("include");
  if (!inc) return doc;
  std::vector<std::string> files;
  if (auto s = inc->value<std::string>()) files.push_back(*s);
  else if (const toml::array* a = inc->as_array()) {
    for (size_t i = 0; i < a->size(); ++i) {
      auto s = a->get(i)->value<std::string>();
      if (!s) TableReader::fail("include[" + std::to_string(i) + "] must be a file name");
      files.push_back(*s);
    }
  } else {
    TableReader::fail("include must be a file name or an array of file names");
  }
  toml::table merged;
  for (const auto& f : files) {
    std::filesystem::path p = f;
    if (p.is_relative()) p = (source.empty() ? std::filesystem::current_path() : source.parent_path()) / p;
    std::ifstream in(p);
    if (!in) TableReader::fail("include: cannot open " + p.string());
    std::stringstream ss;
    ss << in.rdbuf();
    merge_into(merged, read_document(ss.str(), p, depth + 1));
  }
  doc.erase("include");
  merge_into(merged, doc);
  return merged;
}

}  // namespace detail

/// Parses a configuration from TOML text. `source` names the file in messages and anchors includes.
/// \throws ConfigError naming the key and the allowed range.
inline Config parse(const std::string& text, const std::string& source = "") {
  Config cfg;
  cfg.source = source;
  cfg.document = detail::read_document(text, source, 0);
  const toml::table& doc = cfg.document;

  // Top level: only known tables.
  static const std::vector<std::string> core = {"robot", "control", "modes", "initial", "target", "sim"};
  for (const auto& [k, v] : doc) {
    const std::string key(k.str());
    bool known = false;
    for (const auto& s : core) known = known || s == key;
    for (const auto& s : extension_sections()) known = known || s == key;
    if (!known) {
      std::string list;
      for (const auto& s : core) list += (list.empty() ? "" : ", ") + s;
      for (const auto& s : extension_sections()) list += ", " + s;
      TableReader::fail("unknown section [" + key + "]; allowed sections: " + list);
    }
  }

  {
    TableReader r(doc, "robot");
    cfg.robot.n = r.integer("n", 9, 4, kMaxWheels);
    cfg.robot.link_length = r.number("link_length", 0.0685, Range::open_closed(0, 10));
    cfg.robot.joint_limit = r.number("joint_limit", kPi<double> / 2, Range::open_closed(0, kPi<double>));
    r.finish();
  }
  const int n = cfg.robot.n;
  {
    TableReader r(doc, "control");
    auto& c = cfg.control;
    c.wheel = r.integer("wheel", -1, -1, n - 1);
    c.Kp = r.numbers("Kp", c.Kp, 6, Range::positive(), /*allow_scalar=*/true);
    c.kv = r.number("kv", c.kv, Range::non_negative());
    c.ku = r.numbers("ku", c.ku, 3, Range::non_negative());
    c.km = r.numbers("km", c.km, 2, Range::non_negative());
    c.c_phi = r.number("c_phi", c.c_phi, Range::closed(0, kPi<double>));
    c.u_lim = r.number("u_lim", c.u_lim, Range::non_negative());
    c.dt = r.number("dt", c.dt, Range::open_closed(0, 1));
    c.t_sigma = r.number("t_sigma", c.t_sigma, Range::positive());
    c.horizon = r.number("horizon", c.horizon, Range::closed(0, 60));
    c.predict_joint_weight = r.number("predict_joint_weight", 0.0, Range::non_negative());
    c.predict_stop_weight = r.number("predict_stop_weight", 0.0, Range::non_negative());
    c.redundancy = r.string("redundancy", c.redundancy, {"gradient", "clamped"});
    c.scale_redundant = r.boolean("scale_redundant", false);
    c.limit_margin = r.number("limit_margin", 0.05, Range::closed(0, 1));
    c.limit_gain = r.number("limit_gain", 5.0, Range::positive());
    c.predict_centre_weight = r.number("predict_centre_weight", 0.0, Range::non_negative());
    c.predict_error_weight = r.number("predict_error_weight", 0.0, Range::non_negative());
    c.reselect_on_stop = r.boolean("reselect_on_stop", false);
    c.duration = r.number("duration", -1, Range::any());
    if (c.duration != -1 && !(c.duration > 0)) r.fail("[control] duration must be > 0 (or absent)");
    r.finish();
    if (c.t_sigma < c.dt) r.fail("[control] t_sigma = " + std::to_string(c.t_sigma) + " must be >= dt");
  }
  {
    TableReader r(doc, "modes");
    cfg.modes.n_g = r.integer("n_g", 4, 3, n);
    cfg.modes.n_l = r.integer("n_l", 4, 3, n);
    cfg.modes.n_c = r.integer("n_c", 2, 1, n);
    cfg.modes.head_link_in_run = r.boolean("head_link_in_run", false);
    r.finish();
    if (cfg.modes.n_g > n - cfg.modes.n_l)
      r.fail("[modes] n_g = " + std::to_string(cfg.modes.n_g) + " and n_l = " + std::to_string(cfg.modes.n_l) +
             " leave no mode: need n_g <= n - n_l = " + std::to_string(n - cfg.modes.n_l));
  }
  {
    TableReader r(doc, "initial");
    cfg.initial.head = r.numbers("head", cfg.initial.head, 3, Range::any());
    const bool has_phi = r.has("phi");
    cfg.initial.phi = r.numbers("phi", n == 9 ? paper_initial_phi() : std::vector<double>{}, n,
                                Range::closed(-kPi<double>, kPi<double>));
    if (!has_phi && n != 9) r.fail("[initial] phi is required for n != 9 (n values, rad)");
    r.finish();
  }
  {
    TableReader r(doc, "target");
    auto& t = cfg.target;
    t.type = r.string("type", "linear", {"linear", "waypoints"});
    t.relative = r.boolean("relative", false);
    if (t.type == "linear") {
      t.w_e = r.numbers("w_e", t.w_e, 6, Range::any());
      t.t_end = r.number("t_end", t.t_end, Range::positive());
    } else {
      t.times = r.numbers("times", {}, -1, Range::positive());
      t.points = r.rows("points", {}, 6, Range::any());
      if (t.times.empty()) r.fail("[target] times must list at least one time for type = \"waypoints\"");
      if (t.points.size() != t.times.size())
        r.fail("[target] points must have one 6-vector per time: " + std::to_string(t.times.size()) + " times, " +
               std::to_string(t.points.size()) + " points");
      for (size_t i = 1; i < t.times.size(); ++i)
        if (!(t.times[i] > t.times[i - 1])) r.fail("[target] times must be strictly increasing (times[" +
                                                   std::to_string(i) + "])");
    }
    r.finish();
  }
  {
    TableReader r(doc, "sim");
    cfg.sim.substeps = r.integer("substeps", 4, 1, 100);
    r.finish();
  }
  if (cfg.steps() < 1) TableReader::fail("the experiment has no step: duration / dt < 1");
  return cfg;
}

/// Reads and parses a configuration file.
inline Config load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) TableReader::fail("cannot open " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

}  // namespace snakecpp::config
