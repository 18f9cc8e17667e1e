#pragma once
/// \file io/config/config.hpp
/// The experiment configuration: one TOML file drives `snakecpp simulate`, `snake-controller` and the calibration,
/// and one schema checks it for all of them.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("examples/tracking.toml");   // throws ConfigError naming the key
///     cfg.robot.n; cfg.control.gains.kv; cfg.target.times; cfg.mocap.source; cfg.bus.ids; ...
///     auto cfg2 = snakecpp::config::load_file("examples/tracking.toml", {{"control.kv", "0.5"}});   // --set
///     for (const auto& key : snakecpp::config::schema()) ...      // every key, its default, range and meaning
///
/// Every section of every part is read here, each by the reader of the part that owns it ([bus]:
/// firmware/bus_config.hpp, [mocap]: mocap/mocap_config.hpp, [calibration]: calib/calib_config.hpp, the rest
/// below), so a key unknown to the schema is refused by every entry point in the same words. A config with a
/// [spatial] section is of the 3D model (the appendix): some keys then have other defaults (the 3D k_u2 = 0, the
/// handcart target) or do not apply, and the readers say so.
///
/// `include = ["calib.toml"]` at the top level merges the named files first (paths relative to the including
/// file); keys of the including file override theirs; `replace = ["target"]` drops a whole table of the included
/// files first (io/config/document.hpp).
///
/// \warning [initial] phi has no default for n != 9: a straight robot is in singular configuration I.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "snakecpp/calib/calib_config.hpp"
#include "snakecpp/control/settings.hpp"
#include "snakecpp/firmware/bus_config.hpp"
#include "snakecpp/io/config/document.hpp"
#include "snakecpp/io/config/table_reader.hpp"
#include "snakecpp/math/angles.hpp"
#include "snakecpp/math/types.hpp"
#include "snakecpp/mocap/mocap_config.hpp"
#include "snakecpp/planar/modes.hpp"
#include "snakecpp/spatial/modes.hpp"

namespace snakecpp::config {

/// Largest number of control steps of one run ([control] duration / dt): 10^7 steps is 5.8 days at 50 ms, and
/// bounds what a run may allocate.
inline constexpr double kMaxSteps = 1e7;

/// [robot]: the mechanism.
struct Robot {
  int n = 9;                             ///< number of wheels (= yaw joints), 4..kMaxWheels
  double link_length = 0.0685;           ///< link length l [m]
  double joint_limit = kPi<double> / 2;  ///< yaw joint limit phi_lim [rad]
  MassModel mass;                        ///< link_mass, wheel_mass, wheel_track
};

/// [control]: the controller of eqs. (9)-(20), the mode selection of eqs. (17)-(19) and the loop's timing.
struct Control : LoopSettings {
  int wheel = -1;                       ///< wheel of the second control point (0-based; -1: the tail)
  ControllerGains gains;                ///< planar K_p, k_v, k_u, k_m, c_phi, u_lim, redundancy, ...
  spatial::SpatialGains spatial_gains;  ///< the same for the 3D model (12 K_p, the 3D defaults)
  double horizon = 0.0;                 ///< t_p - t_k of eq. (19) [s]; 0 = the paper's t_p = t_k
  PredictionSettings prediction;        ///< the predictive J's weights (steps, dt filled from horizon and dt)
  double duration = -1;                 ///< experiment length [s]; -1: the target's last time
  bool selection_given = false;         ///< the config set `selection` (else each program's default applies)
};

/// [modes]: conditions (ii') and (iii), the support-margin and rest-clearance conditions, and the set-down at
/// a switch (read by every engine and by snake-controller, unlike [engine], which the firmware does not read).
struct Modes {
  ModeRules rules;                     ///< planar n_g, n_l, n_c, head_link_in_run
  spatial::SpatialModeRules spatial;   ///< 3D n_g, n_l, n_c over the grounded middle, pin_ends
  double min_support_margin = SupportCondition{}.min_margin;  ///< [m]; NaN: off
  bool support_margin_predict = SupportCondition{}.predict;   ///< also along the predicted hold
  double set_down = 0.0;               ///< at a switch both modes' wheels stay down this long (control/set_down.hpp) [s]
  double min_lift_clearance = SupportCondition{}.min_lift_clearance;  ///< fraction of the lift height; NaN: off
  bool lift_clearance_predict = SupportCondition{}.lift_predict;      ///< also along the predicted hold
};

/// [initial]: the initial state.
struct Initial {
  std::vector<double> head = {0.0, 0.0, kPi<double>};  ///< p_h(0) = (x_h, y_h, theta_h) (planar)
  std::vector<double> phi;                              ///< phi(0), n values
};

/// [target]: the target trajectory of the regulated variables.
struct Target {
  std::string type = "linear";               ///< "linear" (eq. 21), "waypoints", or (3D) "handcart"
  std::vector<double> w_e = {-0.4, -0.4, kPi<double> / 2, -0.8, -0.4, -kPi<double> / 2};  ///< linear: w_e
  double t_end = 120.0;                      ///< linear: end time; handcart: end of the travel [s]
  std::vector<double> times;                 ///< waypoints: increasing times [s], > 0
  std::vector<std::vector<double>> points;   ///< waypoints: one 6-vector (3D: 12-vector) per time
  bool relative = false;                     ///< w_e / points are offsets from the initial w_0
  double handle_height = -1;                 ///< handcart: height of the handle above the axle plane [m]; -1: initial
  double grip_time = 5.0;                    ///< handcart: time to reach the handle pose [s]
  double distance = 0.5;                     ///< handcart: travel straight ahead in x [m]
};

/// [sim]: the kinematic simulator.
struct Sim {
  int substeps = 4;  ///< RK4 substeps per control period
};

/// [spatial]: the 3D head-and-tail model of the appendix (spatial/model.hpp).
struct Spatial {
  int n_h = 3;                                       ///< pitch joints raising the head
  int n_t = 3;                                       ///< pitch joints raising the tail
  std::vector<double> pitch;                         ///< initial raised pitch angles, n_h + n_t [rad]
  std::vector<double> middle = {0.0, 0.0, 0.0};      ///< initial (x, y, yaw) of the middle (wheel g0) [m, m, rad]
};

/// [engine]: which engine runs the config and what the engines add to the model.
struct Engine {
  std::string type = "kinematic";     ///< the config's engine ("kinematic" or "mujoco"); --engine overrides it
  double link_length_error = 0.0;     ///< the robot's true l minus the controller's [m]
  double friction_scale = 1.0;        ///< MuJoCo: tyre friction times this
  double mass_scale = 1.0;            ///< MuJoCo: every link and tyre mass times this
  double timestep = 0.001;            ///< MuJoCo: physics step [s]
  double settle = 0.3;                ///< MuJoCo: settling before t = 0 [s]
  double lift_angle = 2.0 * kPi<double> / 180;  ///< MuJoCo: a of the +a, -2a, +a lift pattern [rad]
  double friction = 0.77;             ///< MuJoCo: tyre friction (the paper's silicone tyres)
  double wheel_radius = 0.025;        ///< MuJoCo: tyre radius [m]
  double stall_torque = 3.3;          ///< MuJoCo: servo stall torque [N m] (XH430-V350-R)
  double pitch_hinge_limit = 0.5;     ///< MuJoCo: mechanical pitch stop [rad] (3D: 1.2, the raised parts bend 0.55)
  double pitch_kp = 150.0;            ///< MuJoCo: pitch position gain [N m/rad]
  double pitch_kv = 1.0;              ///< MuJoCo: pitch damping [N m s/rad] (3D: 3, the raised parts ring at 10 Hz)
  double frames_every = 0.0;          ///< MuJoCo: a PNG frame every this many seconds into DIR/frames; 0 = none
  int frame_width = 640;              ///< MuJoCo: frame size [px] (3D: 480 x 360)
  int frame_height = 480;             ///< MuJoCo: frame size [px]
  std::string frame_camera = "follow";  ///< MuJoCo planar: "follow" (the centre of mass) or "fixed" (the whole path)
  double lift_hold = 0.0;             ///< MuJoCo planar: after a mode switch u = 0 for this long [s]
  double pitch_rate = 0.0;            ///< MuJoCo planar: speed of the pitch set-points [rad/s]; 0 = at once
  std::string tail_feedback = "mocap";  ///< MuJoCo 3D: the controller's tail error from the "mocap" tail or the "model"
};

/// [object]: what the MuJoCo robot carries. Planar: an upright cylinder caged by the body (Section VI-A); 3D: the
/// handcart (Section VI-B).
struct Object {
  bool present = false;               ///< the config has an [object] table
  double radius = 0.06;               ///< cylinder radius [m]
  double mass = 0.2;                  ///< cylinder mass [kg] (3D: the cart platform, default 0.4)
  double height = 0.06;               ///< cylinder height [m]
  double friction = 0.3;              ///< cylinder-floor and cylinder-robot friction (3D: pipe-fork, default 0.5)
  double x = std::numeric_limits<double>::quiet_NaN();  ///< cylinder centre [m]; NaN: inside the initial body
  double y = std::numeric_limits<double>::quiet_NaN();  ///< cylinder centre [m]
  /// where the cylinder starts: "world" at x, y; "body" moved from there (or from the default inside the body)
  /// straight to `gap` from the nearest tyre or link of the body as it stands at t = 0 (the operator's placement)
  std::string place = "world";
  double gap = 0.002;                 ///< place = "body": clearance to the nearest tyre or link at t = 0 [m]
  double handle_radius = 0.01;        ///< cart: radius of the handle pipe [m]
  double wheel_radius = 0.03;         ///< cart: wheel and caster radius [m]
  double length = 0.45;               ///< cart: platform length along the travel [m]
  double wheel_frictionloss = 5e-4;   ///< cart: axle dry friction of a wheel [N m]
  double tail_reach = 0.05;           ///< cart: the tail fork's arm beyond its axle [m]
  double clearance = 0.001;           ///< cart: gap between the pipe and the fork walls [m]
};

/// A whole configuration: every section, parsed and checked, and the merged document.
struct Config {
  Robot robot;                            ///< [robot]
  Control control;                        ///< [control]
  Modes modes;                            ///< [modes]
  Initial initial;                        ///< [initial]
  Target target;                          ///< [target]
  Sim sim;                                ///< [sim]
  std::optional<Spatial> spatial;         ///< [spatial]: present for the 3D model
  Engine engine;                          ///< [engine]
  Object object;                          ///< [object]
  mocap::MocapConfig mocap;               ///< [mocap]
  firmware::BusConfig bus;                ///< [bus]
  calib::CalibrationConfig calibration;   ///< [calibration]
  toml::table document;                   ///< the merged document (includes and overrides applied)
  std::string source;                     ///< the file it came from ("" for a string)

  /// Whether this is a config of the 3D model.
  bool is_spatial() const { return spatial.has_value(); }
  /// The wheel of the second control point, resolved (-1 -> n - 1).
  int wheel() const { return control.wheel < 0 ? robot.n - 1 : control.wheel; }
  /// Experiment length [s].
  double duration() const {
    if (control.duration > 0) return control.duration;
    if (target.type == "waypoints") return target.times.empty() ? 0.0 : target.times.back();
    return target.t_end;
  }
  /// Number of control steps of the experiment (at most kMaxSteps).
  int steps() const { return static_cast<int>(std::lround(duration() / control.dt)); }
  /// The predictive selection's settings (horizon in steps of dt).
  PredictionSettings prediction() const {
    PredictionSettings p = control.prediction;
    p.steps = static_cast<int>(std::lround(control.horizon / control.dt));
    p.dt = control.dt;
    return p;
  }
  /// The mode filter's settings.
  SupportCondition support() const {
    SupportCondition s;
    s.min_margin = modes.min_support_margin;
    s.predict = modes.support_margin_predict;
    s.mass = robot.mass;
    s.min_lift_clearance = modes.min_lift_clearance;
    s.lift_predict = modes.lift_clearance_predict;
    // The lift shape the modes are commanded with: the MuJoCo bench's ([engine] lift_angle, pitch_hinge_limit);
    // snake-controller puts its [bus] lift_angle and pitch_limit here (firmware/firmware_loop.hpp).
    s.lift.lift_height = 2 * robot.link_length * std::sin(engine.lift_angle);
    s.lift.track = robot.mass.wheel_track;
    s.lift.limit = engine.pitch_hinge_limit;
    return s;
  }
};

/// The paper's phi(0) for n = 9. The paper lists 7 values, [pi/6, -pi/6, -pi/6, 0, 0, pi/6, pi/6]; we append two
/// zeros at the tail end (docs/conventions.md).
inline std::vector<double> paper_initial_phi() {
  const double a = kPi<double> / 6;
  return {a, -a, -a, 0, 0, a, a, 0, 0};
}

/// The top-level tables of the schema.
inline const std::vector<std::string>& sections() {
  static const std::vector<std::string> s = {"robot", "control", "modes", "initial", "target", "sim", "spatial",
                                             "engine", "object", "mocap", "bus", "calibration"};
  return s;
}

namespace detail {

template <typename Vec>
std::vector<double> to_std(const Vec& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}
inline void require_positive_int(TableReader& r, const std::string& key, double v) {
  if (v != std::floor(v)) r.fail(r.where(key) + " must be a whole number");
}

inline void read_robot(const toml::table& doc, Config& c, Schema* schema) {
  TableReader r(doc, "robot", schema);
  auto& b = c.robot;
  b.n = r.integer("n", b.n, 4, kMaxWheels, "wheels = yaw joints; 2n links, 2n - 1 joints");
  b.link_length = r.number("link_length", b.link_length, Range::open_closed(0, 10), "l, the link length [m]");
  b.joint_limit = r.number("joint_limit", b.joint_limit, Range::open_closed(0, kPi<double>),
                           "phi_lim, the yaw joint limit reported against and used by redundancy = \"clamped\" [rad]");
  b.mass.link_mass = r.number("link_mass", b.mass.link_mass, Range::open_closed(0, 100),
                              "mass of each link [kg] (support margin, MuJoCo)");
  b.mass.wheel_mass = r.number("wheel_mass", b.mass.wheel_mass, Range::closed(0, 100),
                               "mass of each tyre [kg] (support margin, MuJoCo)");
  // A tyre sits outside its link: the XH430 link is 28.5 mm wide (ROBOTIS e-Manual, XH430-W350 dimensions), so the
  // offset exceeds its half width; MuJoCo's model refuses anything less.
  b.mass.wheel_track = r.number("wheel_track", b.mass.wheel_track, Range::open_closed(0.0143, 1),
                                "lateral offset of each tyre from its axle centre, beyond the link's half width [m] "
                                "(support margin, MuJoCo)");
  r.finish();
}

inline void read_control(const toml::table& doc, Config& c, Schema* schema, bool spatial) {
  const int n = c.robot.n;
  TableReader r(doc, "control", schema, "");
  auto& k = c.control;
  k.wheel = r.integer("wheel", k.wheel, -1, n - 1, "second control point, 0-based wheel index; -1 = the tail wheel",
                      "", "-1 <= wheel <= n - 1");
  // The gains: the planar ones, or the 3D ones with their own defaults and a 12-value K_p.
  auto read_gains = [&](auto& g, int kp_size) {
    const auto kp = r.numbers("Kp", to_std(g.Kp), kp_size, Range::positive(), true,
                              "diagonal of K_p [1/s]: one number, or 6 values (3D: 12)", "4", spatial ? "12" : "6");
    for (int i = 0; i < kp_size; ++i) g.Kp(i) = kp[i];
    g.kv = r.number("kv", g.kv, Range::non_negative(), "k_v, the gain of the redundant input");
    const auto ku = r.numbers("ku", to_std(g.ku), 3, Range::non_negative(), false,
                              "k_{u,1..3} of eq. (12): joint limits, singular configuration I, II",
                              "[0.6, 0.8, 0] (3D: [0.6, 0, 0])");
    g.ku << ku[0], ku[1], ku[2];
    const auto km = r.numbers("km", to_std(g.km), 2, Range::non_negative(), false, "k_{m,1..2} of eq. (17)");
    g.km << km[0], km[1];
    g.c_phi = r.number("c_phi", g.c_phi, Range::closed(0, kPi<double>), "c_phi of eq. (13) [rad]");
    g.u_lim = r.number("u_lim", g.u_lim, Range::non_negative(), "u_lim of eq. (20) [rad/s]; 0 = off");
    const std::string rule = r.string("constraint", to_string(g.constraint), {"stop", "scale"},
                                      "eq. (20) past u_lim: u = 0 (the paper), or u scaled to u_lim with the "
                                      "reference time slowed by the same factor (ours)");
    g.constraint = rule == "scale" ? InputConstraint::scale : InputConstraint::stop;
    g.catch_up = r.number("catch_up", g.catch_up, Range::non_negative(),
                          "scale: the reference catches up its lag at rate 1 + catch_up * lag [1/s], "
                          "catch_up * dt <= 1");
    g.max_rate = r.number("max_rate", g.max_rate, Range::closed(1, 10),
                          "scale: the fastest rate of the reference while it catches up");
  };
  if (spatial) read_gains(k.spatial_gains, 12);
  else read_gains(k.gains, 6);
  k.dt = r.number("dt", k.dt, Range::open_closed(0, 1), "control period [s]");
  k.t_sigma = r.number("t_sigma", k.t_sigma, Range::positive(), "mode switching period [s], >= dt");
  k.reselect_on_stop = r.boolean("reselect_on_stop", k.reselect_on_stop,
                                 "a step stopped (or, with constraint = \"scale\", scaled) by eq. (20) selects again "
                                 "at once among the modes it does not bind for (ours; the paper waits for the next "
                                 "t_sigma)");
  k.selection_given = r.has("selection");
  k.selection = r.string("selection", to_string(k.selection), {"in_cycle", "thread"},
                         "where the mode selection runs: in the step at t_k, applied at once (the default of "
                         "`snakecpp simulate`), or in a thread of its own on the state at t_k forecast to t_k + "
                         "t_sigma, applied there (the default of snake-controller)") == "thread"
                    ? SelectionTiming::thread
                    : SelectionTiming::in_cycle;
  k.horizon = r.number("horizon", k.horizon, Range::closed(0, 60),
                       "t_p - t_k of eq. (19) [s]; 0 = the paper's t_p = t_k");
  auto& p = k.prediction;
  p.joint_weight = r.number("predict_joint_weight", p.joint_weight, Range::non_negative(),
                            "predictive J: penalty on the worst predicted joint excess over c_phi");
  p.stop_weight = r.number("predict_stop_weight", p.stop_weight, Range::non_negative(),
                           "predictive J: penalty on the fraction of predicted stopped steps");
  p.centre_weight = r.number("predict_centre_weight", p.centre_weight, Range::non_negative(),
                             "predictive J: penalty on sum phi^2 at the end of the horizon");
  p.error_weight = r.number("predict_error_weight", p.error_weight, Range::non_negative(),
                            "predictive J: penalty on the largest predicted position error [1/m]");
  p.speed_weight = r.number("predict_speed_weight", p.speed_weight, Range::non_negative(),
                            "predictive J: penalty on the mean predicted joint speed beyond predict_speed_free "
                            "[s/rad]");
  p.speed_free = r.number("predict_speed_free", p.speed_free, Range::closed(0, 100),
                          "joint speed up to which predict_speed_weight costs nothing [rad/s]");
  p.vm_floor = r.number("predict_vm_floor", p.vm_floor, Range::non_negative(),
                        "V_m of eq. (17) below which a predicted step counts against its mode");
  p.vm_weight = r.number("predict_vm_weight", p.vm_weight, Range::non_negative(),
                         "predictive J: penalty on the fraction of predicted steps with V_m < predict_vm_floor");
  p.switch_weight = r.number("predict_switch_weight", p.switch_weight, Range::non_negative(),
                             "J: penalty on the fraction of wheels that a switch to the mode lifts or lowers");
  // The planar controller's joint-limit options (the 3D controller has the gradient resolution only).
  auto& g = k.gains;
  const std::string red = r.string("redundancy", to_string(g.redundancy), {"gradient", "clamped"},
                                   "eq. (9) as written, or with hard joint limits (planar)");
  g.redundancy = red == "clamped" ? Redundancy::clamped : Redundancy::gradient;
  g.scale_redundant = r.boolean("scale_redundant", g.scale_redundant,
                                "scale the redundant input into the headroom under u_lim (planar)");
  g.limit_margin = r.number("limit_margin", g.limit_margin, Range::closed(0, 1),
                            "clamped: the joints stay within joint_limit - limit_margin [rad]");
  g.limit_gain = r.number("limit_gain", g.limit_gain, Range::positive(),
                          "clamped: approach rate to the limit [1/s], limit_gain dt <= 1");
  k.duration = r.number("duration", k.duration, Range::any(), "experiment length [s]", "the target's end");
  if (k.duration != -1 && !(k.duration > 0)) r.fail("[control] duration must be > 0 (or absent)");
  r.finish();
  if (k.t_sigma < k.dt) r.fail("[control] t_sigma = " + TableReader::fmt(k.t_sigma) + " must be >= dt");
  {
    const double catch_up = spatial ? k.spatial_gains.catch_up : k.gains.catch_up;
    if (catch_up * k.dt > 1)
      r.fail("[control] catch_up = " + TableReader::fmt(catch_up) + " is out of range: need catch_up * dt <= 1 (dt = " +
             TableReader::fmt(k.dt) + ")");
  }
  if (k.horizon / k.dt > kMaxPredictionSteps)
    r.fail("[control] horizon / dt = " + TableReader::fmt(k.horizon / k.dt) + " steps is out of range: need <= " +
           std::to_string(kMaxPredictionSteps));
  if (spatial) {
    if (g.redundancy != Redundancy::gradient || g.scale_redundant)
      r.fail("[control] redundancy = \"clamped\" and scale_redundant are planar only: the 3D controller resolves the "
             "redundant input by the gradient of eq. (9)");
    if (k.wheel != -1 && k.wheel != n - 1)
      r.fail("[control] wheel = " + std::to_string(k.wheel) + ": the 3D model's second control point is the tail "
             "(wheel = -1)");
  }
  g.joint_limit = c.robot.joint_limit;
}

inline void read_modes(const toml::table& doc, Config& c, Schema* schema, bool spatial) {
  const int n = c.robot.n;
  TableReader r(doc, "modes", schema);
  auto& m = c.modes;
  if (!spatial) {
    m.rules.n_g = r.integer("n_g", m.rules.n_g, 3, n, "fewest grounded wheels, condition (ii')", "", "3 <= n_g <= n");
    m.rules.n_l = r.integer("n_l", m.rules.n_l, 3, n, "fewest lifted wheels, condition (ii')", "", "3 <= n_l <= n");
    m.rules.n_c = r.integer("n_c", m.rules.n_c, 1, n, "longest run of adjacent lifted wheels, condition (iii)", "",
                            "1 <= n_c <= n");
    if (m.rules.n_g > n - m.rules.n_l)
      r.fail("[modes] n_g = " + std::to_string(m.rules.n_g) + " and n_l = " + std::to_string(m.rules.n_l) +
             " leave no mode: need n_g <= n - n_l = " + std::to_string(n - m.rules.n_l));
  } else {
    // Over the grounded middle of the 3D model (spatial/modes.hpp checks them against its size).
    m.spatial.n_g = r.integer("n_g", m.spatial.n_g, 3, n, "fewest grounded wheels, condition (ii')", "", "3 <= n_g <= n");
    m.spatial.n_l = r.integer("n_l", m.spatial.n_l, 0, n, "fewest lifted wheels, condition (ii')", "", "0 <= n_l <= n");
    m.spatial.n_c = r.integer("n_c", m.spatial.n_c, 1, n, "longest run of adjacent lifted wheels, condition (iii)");
  }
  m.rules.head_link_in_run = r.boolean("head_link_in_run", m.rules.head_link_in_run,
                                       "(iii) counts the wheel-less head link in a lifted run at the head end: the "
                                       "paper's 66 candidates (planar)");
  m.spatial.pin_ends = r.boolean("pin_ends", m.spatial.pin_ends,
                                 "3D: wheels g0 and g1, which carry the raised head and tail, stay grounded");
  m.min_support_margin = r.number("min_support_margin", m.min_support_margin, Range::closed(-0.1, 0.1),
                                  "leave out candidates whose centre of mass is closer than this to the edge of their "
                                  "grounded tyres (planar) [m]", "off");
  m.support_margin_predict = r.boolean("support_margin_predict", m.support_margin_predict,
                                       "the support margin must also hold along the predicted hold (t_sigma)");
  m.set_down = r.number("set_down", m.set_down, Range::closed(0, 0.5),
                        "at a mode switch the wheels grounded in the old or the new mode stay down this long before "
                        "the new mode's lifted wheels rise (snake-controller, MuJoCo; the kinematic engine lifts at "
                        "once) [s]");
  m.min_lift_clearance = r.number("min_lift_clearance", m.min_lift_clearance, Range::closed(0, 1),
                                  "leave out candidates whose lifted tyres, with the body at rest in the mode's lift "
                                  "shape, stay lower than this fraction of the lift height (planar)", "off");
  m.lift_clearance_predict = r.boolean("lift_clearance_predict", m.lift_clearance_predict,
                                       "the lift clearance must also hold along the predicted hold (t_sigma)");
  r.finish();
  if (spatial && m.rules.head_link_in_run) r.fail("[modes] head_link_in_run applies to the planar model only");
  if (!spatial && r.has("pin_ends")) r.fail("[modes] pin_ends applies to the 3D model only (a [spatial] config)");
  if (spatial && std::isfinite(m.min_support_margin))
    r.fail("[modes] min_support_margin is planar only: the 3D model has no support condition yet");
  if (m.support_margin_predict && !std::isfinite(m.min_support_margin))
    r.fail("[modes] support_margin_predict needs min_support_margin");
  if (spatial && std::isfinite(m.min_lift_clearance))
    r.fail("[modes] min_lift_clearance is planar only: the 3D model has no lift shape of its modes");
  if (m.lift_clearance_predict && !std::isfinite(m.min_lift_clearance))
    r.fail("[modes] lift_clearance_predict needs min_lift_clearance");
}

inline void read_initial(const toml::table& doc, Config& c, Schema* schema, bool spatial) {
  const int n = c.robot.n;
  TableReader r(doc, "initial", schema);
  c.initial.head = r.numbers("head", c.initial.head, 3, Range::any(), false,
                             "p_h(0) = (x_h, y_h, theta_h) [m, m, rad] (planar; the 3D pose follows from [spatial] middle)");
  const bool has_phi = r.has("phi");
  c.initial.phi = r.numbers("phi", n == 9 ? paper_initial_phi() : std::vector<double>{}, n,
                            Range::closed(-kPi<double>, kPi<double>), false, "phi(0), the yaw joints [rad]",
                            "the paper's Section V for n = 9; required otherwise", "n");
  if (!has_phi && n != 9) r.fail("[initial] phi is required for n != 9 (n values, rad)");
  r.finish();
  if (spatial && r.has("head"))
    r.fail("[initial] head does not apply to the 3D model: its initial pose follows from [spatial] middle");
}

inline void read_target(const toml::table& doc, Config& c, Schema* schema, bool spatial) {
  TableReader r(doc, "target", schema);
  auto& t = c.target;
  const int dim = spatial ? 12 : 6;
  t.type = r.string("type", spatial ? "handcart" : t.type, {"linear", "waypoints", "handcart"},
                    "eq. (21) (planar), piecewise linear through waypoints, or the handcart push (3D)");
  t.relative = r.boolean("relative", t.relative, "w_e / points are offsets from the initial w_0");
  t.w_e = r.numbers("w_e", t.w_e, 6, Range::any(), false, "linear: the terminal w of eq. (21)");
  t.t_end = r.number("t_end", t.t_end, Range::positive(), "linear: the end time of eq. (21); handcart: end of the push [s]",
                     "120 (handcart: 60)");
  if (spatial && !r.has("t_end")) t.t_end = 60.0;
  t.times = r.numbers("times", {}, -1, Range::positive(), false, "waypoints: strictly increasing times [s]");
  t.points = r.rows("points", {}, dim, Range::any(), "waypoints: one w per time (6 values; 3D: 12)");
  t.handle_height = r.number("handle_height", t.handle_height, Range::any(),
                             "handcart: handle height above the axle plane [m]", "the initial head height");
  t.grip_time = r.number("grip_time", t.grip_time, Range::positive(), "handcart: time to reach the handle pose [s]");
  t.distance = r.number("distance", t.distance, Range::any(), "handcart: the push straight ahead in x [m]");
  r.finish();
  // Which keys go with which type (a key of another type is a mistake, not something to ignore).
  auto only = [&](const char* key, std::initializer_list<const char*> types) {
    if (!r.has(key)) return;
    for (const char* ty : types)
      if (t.type == ty) return;
    std::string list;
    for (const char* ty : types) list += (list.empty() ? "\"" : " or \"") + std::string(ty) + "\"";
    r.fail("[target] " + std::string(key) + " applies to type = " + list + ", not \"" + t.type + "\"");
  };
  only("w_e", {"linear"});
  only("t_end", {"linear", "handcart"});
  only("times", {"waypoints"});
  only("points", {"waypoints"});
  only("relative", {"linear", "waypoints"});
  for (const char* key : {"handle_height", "grip_time", "distance"}) only(key, {"handcart"});
  if (spatial && t.type == "linear") r.fail("[target] type = \"linear\" is planar: the 3D model takes \"handcart\" or \"waypoints\"");
  if (!spatial && t.type == "handcart") r.fail("[target] type = \"handcart\" needs the 3D model (a [spatial] section)");
  if (t.type == "waypoints") {
    if (t.times.empty()) r.fail("[target] times must list at least one time for type = \"waypoints\"");
    if (t.points.size() != t.times.size())
      r.fail("[target] points must have one " + std::to_string(dim) + "-vector per time: " +
             std::to_string(t.times.size()) + " times, " + std::to_string(t.points.size()) + " points");
    for (size_t i = 1; i < t.times.size(); ++i)
      if (!(t.times[i] > t.times[i - 1]))
        r.fail("[target] times must be strictly increasing (times[" + std::to_string(i) + "])");
  }
  if (t.type == "handcart") {
    const double reach = 2 * c.robot.n * c.robot.link_length;
    if (t.handle_height != -1 && !(t.handle_height > 0 && t.handle_height <= reach))
      r.fail("[target] handle_height = " + TableReader::fmt(t.handle_height) +
             " is out of range: need 0 < handle_height <= 2 n l = " + TableReader::fmt(reach) + " (or absent)");
    if (!(t.t_end > t.grip_time))
      r.fail("[target] t_end = " + TableReader::fmt(t.t_end) + " must be > grip_time = " + TableReader::fmt(t.grip_time));
  }
}

inline void read_sim(const toml::table& doc, Config& c, Schema* schema) {
  TableReader r(doc, "sim", schema);
  c.sim.substeps = r.integer("substeps", c.sim.substeps, 1, 100, "RK4 substeps per control period (kinematic engine)");
  r.finish();
}

inline void read_spatial(const toml::table& doc, Config& c, Schema* schema) {
  const int n = c.robot.n;
  TableReader r(doc, "spatial", schema, "spatial");
  Spatial s;
  s.n_h = r.integer("n_h", s.n_h, 0, n - 1, "pitch joints raising the head", "", "0 <= n_h <= n - 1");
  s.n_t = r.integer("n_t", s.n_t, 0, n - 1, "pitch joints raising the tail", "", "0 <= n_t <= n - 1");
  if (!r.has("pitch") && s.n_h + s.n_t > 0 && !schema)
    r.fail("[spatial] pitch is required: n_h + n_t = " + std::to_string(s.n_h + s.n_t) + " values [rad]");
  s.pitch = r.numbers("pitch", {}, s.n_h + s.n_t, Range::closed(-kPi<double> / 2, kPi<double> / 2), false,
                      "initial angles of the raised pitch joints, head then tail [rad] (required)", "", "n_h + n_t");
  s.middle = r.numbers("middle", s.middle, 3, Range::any(), false,
                       "initial (x, y, yaw) of the grounded middle's first wheel on the floor [m, m, rad]");
  auto& g = c.control.spatial_gains;
  g.fd_step = r.number("fd_step", g.fd_step, Range::open_closed(0, 1e-3),
                       "step of the central differences in eta [rad]");
  r.moved("Kp", "[control] Kp (12 values, or one)");
  r.moved("pin_ends", "[modes] pin_ends");
  r.moved("reselect_on_stop", "[control] reselect_on_stop");
  r.moved("target", "[target] type");
  for (const char* k : {"handle_height", "grip_time", "distance", "t_end", "times", "points", "relative"})
    r.moved(k, std::string("[target] ") + k);
  r.finish();
  if (!schema) {
    try {
      (void)spatial::SpatialModeld(n, c.robot.link_length, s.n_h, s.n_t);
    } catch (const std::invalid_argument& e) {
      r.fail(std::string("[spatial] n_h / n_t: ") + e.what());
    }
  }
  c.spatial = s;
}

inline void read_engine(const toml::table& doc, Config& c, Schema* schema, bool spatial) {
  TableReader r(doc, "engine", schema);
  auto& e = c.engine;
  if (spatial) {  // the 3D robot's raised parts: a wider pitch range and more damping (docs/handcart_mujoco.md)
    e.pitch_hinge_limit = 1.2;
    e.pitch_kv = 3.0;
    e.frame_width = 480;
    e.frame_height = 360;
  }
  e.type = r.string("type", e.type, {"kinematic", "mujoco"}, "the engine that runs this config (--engine overrides it)");
  e.link_length_error = r.number("link_length_error", e.link_length_error, Range::closed(-0.1, 0.1),
                                 "the robot's true l minus the controller's [m]");
  e.friction_scale = r.number("friction_scale", e.friction_scale, Range::closed(0.1, 10),
                              "MuJoCo: tyre friction times this (the kinematic engine refuses it)");
  e.mass_scale = r.number("mass_scale", e.mass_scale, Range::closed(0.1, 10),
                          "MuJoCo: every link and tyre mass times this (the kinematic engine refuses it)");
  // The tyre-floor contact's solref time constant is 4 ms, and MuJoCo's docs ask for at least two physics steps
  // per time constant (mujoco.readthedocs.io, "Solver parameters"), hence at most 2 ms.
  e.timestep = r.number("timestep", e.timestep, Range::open_closed(0, 0.002),
                        "MuJoCo: physics step [s] (at most half the tyre contact's 4 ms time constant)");
  e.settle = r.number("settle", e.settle, Range::closed(0, 10), "MuJoCo: settling on the wheels before t = 0 [s]");
  e.lift_angle = r.number("lift_angle", e.lift_angle, Range::open_closed(0, 0.35),
                          "MuJoCo: a of the +a, -2a, +a lift pattern [rad]");
  e.friction = r.number("friction", e.friction, Range::open_closed(0, 5), "MuJoCo: tyre friction");
  e.wheel_radius = r.number("wheel_radius", e.wheel_radius, Range::open_closed(0, 0.2), "MuJoCo: tyre radius [m]");
  e.stall_torque = r.number("stall_torque", e.stall_torque, Range::open_closed(0, 100),
                            "MuJoCo: servo stall torque [N m]");
  e.pitch_hinge_limit = r.number("pitch_hinge_limit", e.pitch_hinge_limit, Range::open_closed(0, kPi<double> / 2),
                                 "MuJoCo: mechanical pitch stop [rad]", "0.5 (3D: 1.2)");
  e.pitch_kp = r.number("pitch_kp", e.pitch_kp, Range::open_closed(0, 1e5), "MuJoCo: pitch position gain [N m/rad]");
  e.pitch_kv = r.number("pitch_kv", e.pitch_kv, Range::open_closed(0, 1e4), "MuJoCo: pitch damping [N m s/rad]",
                        "1 (3D: 3)");
  e.frames_every = r.number("frames_every", e.frames_every, Range::closed(0, 1e4),
                            "MuJoCo: a PNG frame every this many seconds into DIR/frames [s]; 0 = none");
  e.frame_width = r.integer("frame_width", e.frame_width, 16, 4096, "MuJoCo: frame width [px]", "640 (3D: 480)");
  e.frame_height = r.integer("frame_height", e.frame_height, 16, 4096, "MuJoCo: frame height [px]", "480 (3D: 360)");
  e.frame_camera = r.string("frame_camera", e.frame_camera, {"follow", "fixed"},
                            "MuJoCo planar: aimed at the centre of mass, or one view of the whole target path");
  e.lift_hold = r.number("lift_hold", e.lift_hold, Range::closed(0, 1),
                         "MuJoCo planar: after a mode switch, u = 0 for this long while the wheels lift [s]");
  e.pitch_rate = r.number("pitch_rate", e.pitch_rate, Range::closed(0, 100),
                          "MuJoCo planar: speed of the pitch set-points towards a new mode's shape [rad/s]; 0 = at once");
  e.tail_feedback = r.string("tail_feedback", e.tail_feedback, {"mocap", "model"},
                             "MuJoCo 3D: the controller's tail error against the mocap tail or the model's");
  r.moved("seed", "[mocap] seed");
  r.moved("link_mass", "[robot] link_mass");
  r.moved("wheel_mass", "[robot] wheel_mass");
  r.moved("support_margin", "[modes] min_support_margin");
  r.moved("support_margin_predict", "[modes] support_margin_predict");
  r.moved("km", "[control] km (examples/handcart_mujoco.toml sets it for MuJoCo)");
  r.moved("set_down_first", "[modes] set_down (snake-controller reads it too)");
  r.finish();
  if (e.lift_angle >= e.pitch_hinge_limit / 2)
    r.fail("[engine] lift_angle = " + TableReader::fmt(e.lift_angle) + " must be < pitch_hinge_limit / 2 = " +
           TableReader::fmt(e.pitch_hinge_limit / 2));
  if (!spatial) {
    if (r.has("tail_feedback")) r.fail("[engine] tail_feedback applies to the 3D model only");
  } else {
    for (const char* k : {"frame_camera", "lift_hold", "pitch_rate"})
      if (r.has(k)) r.fail(std::string("[engine] ") + k + " applies to the planar model only");
  }
}

inline void read_object(const toml::table& doc, Config& c, Schema* schema, bool spatial) {
  auto& o = c.object;
  o.present = doc.get("object") != nullptr;
  if (!spatial) {
    TableReader r(doc, "object", schema, "planar");
    o.radius = r.number("radius", o.radius, Range::open_closed(0, 1), "MuJoCo: the caged cylinder's radius [m]");
    o.mass = r.number("mass", o.mass, Range::open_closed(0, 100), "MuJoCo: the cylinder's mass [kg] (3D: the cart's)");
    o.height = r.number("height", o.height, Range::open_closed(0, 1), "MuJoCo: the cylinder's height [m]");
    o.friction = r.number("friction", o.friction, Range::open_closed(0, 5),
                          "MuJoCo: cylinder-floor and cylinder-robot friction (3D: pipe-fork)");
    o.x = r.number("x", o.x, Range::any(), "MuJoCo: the cylinder's centre [m]", "inside the initial body");
    o.y = r.number("y", o.y, Range::any(), "MuJoCo: the cylinder's centre [m]", "inside the initial body");
    // A robot's operator sets the object down against the body as it stands, not at coordinates: "body" keeps the
    // start gap whatever [initial] phi (and a campaign's initial_phi_noise) does to the body's shape.
    o.place = r.string("place", o.place, {"world", "body"},
                       "MuJoCo: where the cylinder starts: at x, y (\"world\"), or moved from there (from the default "
                       "inside the body without x, y) straight to `gap` from the nearest tyre or link of the body as "
                       "it stands at t = 0 (\"body\")");
    o.gap = r.number("gap", o.gap, Range::closed(0, 0.05),
                     "MuJoCo, place = \"body\": clearance between the cylinder and the nearest tyre or link at "
                     "t = 0 [m]");
    const bool has_gap = r.has("gap");
    r.finish();
    if (std::isnan(o.x) != std::isnan(o.y)) r.fail("[object] x and y go together: give both or neither");
    if (has_gap && o.place != "body")
      r.fail("[object] gap applies to place = \"body\" only (place = \"" + o.place + "\")");
    return;
  }
  TableReader r(doc, "object", schema, "spatial");
  o.mass = 0.4;
  o.friction = 0.5;
  o.mass = r.number("mass", o.mass, Range::open_closed(0, 100), "MuJoCo 3D: the cart platform's mass [kg]", "0.4 (3D)");
  o.friction = r.number("friction", o.friction, Range::open_closed(0, 5), "MuJoCo 3D: pipe-fork friction", "0.5 (3D)");
  o.handle_radius = r.number("handle_radius", o.handle_radius, Range::open_closed(0, 0.03),
                             "MuJoCo 3D: radius of the handle pipe [m]");
  o.wheel_radius = r.number("wheel_radius", o.wheel_radius, Range::open_closed(0, 0.2),
                            "MuJoCo 3D: cart wheel and caster radius [m]");
  o.length = r.number("length", o.length, Range::open_closed(0, 5), "MuJoCo 3D: platform length along the travel [m]");
  o.wheel_frictionloss = r.number("wheel_frictionloss", o.wheel_frictionloss, Range::open_closed(0, 1),
                                  "MuJoCo 3D: axle dry friction of a cart wheel [N m]");
  o.tail_reach = r.number("tail_reach", o.tail_reach, Range::open_closed(0, 1),
                          "MuJoCo 3D: the tail fork's arm beyond its axle [m]");
  o.clearance = r.number("clearance", o.clearance, Range::open_closed(0, 0.005),
                         "MuJoCo 3D: gap between the pipe and the fork walls [m]");
  r.finish();
}

/// Every section of `doc` into `c`; `schema` records the keys. `spatial`: read as a config of the 3D model.
inline void read_all(const toml::table& doc, Config& c, Schema* schema, bool spatial) {
  for (const auto& [k, v] : doc) {
    const std::string key(k.str());
    const auto& all = sections();
    if (std::find(all.begin(), all.end(), key) == all.end()) {
      std::string list;
      for (const auto& s : all) list += (list.empty() ? "" : ", ") + s;
      TableReader::fail("unknown section [" + key + "]; allowed sections: " + list);
    }
    if (!v.is_table()) TableReader::fail("[" + key + "] must be a table");
  }
  read_robot(doc, c, schema);
  read_control(doc, c, schema, spatial);
  read_modes(doc, c, schema, spatial);
  read_initial(doc, c, schema, spatial);
  read_target(doc, c, schema, spatial);
  read_sim(doc, c, schema);
  if (spatial) read_spatial(doc, c, schema);
  read_engine(doc, c, schema, spatial);
  read_object(doc, c, schema, spatial);
  const Context ctx{c.robot.n, c.robot.link_length, c.control.dt, spatial};
  c.mocap = mocap::read_mocap_config(doc, ctx, schema);
  c.bus = firmware::read_bus_config(doc, ctx, schema);
  c.calibration = calib::read_calibration_config(doc, ctx, schema);
}

}  // namespace detail

/// A dotted-key override: "section.key" and its value as TOML text ("0.5", "[1, 2]", "\"clamped\"").
using Override = std::pair<std::string, std::string>;

/// Parses a configuration from TOML text. `source` names the file in messages and anchors includes; `overrides`
/// are applied to the merged document before it is read. \throws ConfigError naming the key and the allowed range.
inline Config parse(const std::string& text, const std::string& source = "", const std::vector<Override>& overrides = {}) {
  Config cfg;
  cfg.source = source;
  cfg.document = read_document(text, source, 0);
  for (const auto& [key, value] : overrides) {
    const toml::table v = override_value(key, value);
    apply_override(cfg.document, key, *v.get("v"));
  }
  const toml::table& doc = cfg.document;
  const bool spatial = doc.get("spatial") != nullptr;
  detail::read_all(doc, cfg, nullptr, spatial);
  const double steps = cfg.duration() / cfg.control.dt;
  if (!(steps >= 0.5))
    TableReader::fail("the experiment has no step: duration / dt = " + TableReader::fmt(steps) + " < 1");
  if (steps > kMaxSteps)
    TableReader::fail("[control] duration / dt = " + TableReader::fmt(steps) + " steps is out of range: need <= " +
                      TableReader::fmt(kMaxSteps) + " (duration " + TableReader::fmt(cfg.duration()) + " s, dt " +
                      TableReader::fmt(cfg.control.dt) + " s)");
  return cfg;
}

/// Reads and parses a configuration file.
inline Config load_file(const std::string& path, const std::vector<Override>& overrides = {}) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    TableReader::fail(path + (std::filesystem::exists(path, ec) ? " is not a regular file" : ": no such file"));
  std::ifstream in(path);
  if (!in) TableReader::fail("cannot open " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path, overrides);
}

/// Every key of every section: its type, default, allowed values and meaning, for both models (a key whose
/// `models` is "planar" or "spatial" applies to that model only, or has that model's default there).
inline Schema schema() {
  Schema planar, spatial;
  {
    Config c;
    detail::read_all(toml::table{}, c, &planar, false);
  }
  {
    Config c;
    toml::table doc;
    doc.insert("spatial", toml::table{});
    try {
      detail::read_all(doc, c, &spatial, true);
    } catch (const ConfigError&) {
      // An empty [spatial] lacks its required keys; the readers have recorded every key by then.
    }
  }
  Schema out;
  for (const auto& k : planar) {
    bool in_spatial = false;
    for (const auto& s : spatial) in_spatial = in_spatial || (s.section == k.section && s.key == k.key);
    KeyInfo info = k;
    if (info.models.empty()) info.models = in_spatial ? "" : "planar";
    out.push_back(info);
  }
  for (const auto& s : spatial) {
    bool in_planar = false;
    for (const auto& k : planar) in_planar = in_planar || (s.section == k.section && s.key == k.key);
    if (!in_planar) {
      KeyInfo info = s;
      info.models = "spatial";
      out.push_back(info);
    }
  }
  return out;
}

}  // namespace snakecpp::config
