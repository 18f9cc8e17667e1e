// Bindings of the config (io/config/config.hpp): the parsed sections as read-only classes, the schema, and the
// loaders with dotted-key overrides. Python reads what the C++ parser checked; it never parses TOML itself.
#include <sstream>

#include "common.hpp"
#include "snakecpp/io/config/config.hpp"

namespace snakecpp::python {

namespace {

template <typename Vec>
Eigen::VectorXd vec(const Vec& v) {
  return Eigen::VectorXd(v);
}

/// "[section] key: meaning [unit]" from the schema, so that help() on a section's field says what
/// docs/configuration.md says, from the one table both are written from. A key missing from the schema is a bug in
/// this file: it fails the import (every test), not silently at a user's help().
std::string key_doc(const config::Schema& keys, const std::string& section, const std::string& key) {
  for (const auto& k : keys)
    if (k.section == section && k.key == key) return "[" + section + "] " + key + ": " + k.doc;
  throw std::logic_error("bind_config: no schema entry [" + section + "] " + key);
}

}  // namespace

void bind_config(py::module_& m) {
  using namespace config;
  const Schema keys = schema();
  // doc("robot", "n"): the schema's text of [robot] n (held in a std::string until the end of the statement, which
  // pybind11 copies).
  const auto doc = [&keys](const char* section, const char* key) { return key_doc(keys, section, key); };

  py::class_<KeyInfo>(m, "ConfigKey", "One key of the config schema.")
      .def_readonly("section", &KeyInfo::section, "the table, e.g. 'control'")
      .def_readonly("key", &KeyInfo::key, "the key, e.g. 'kv'")
      .def_readonly("type", &KeyInfo::type, "'number', 'integer', 'bool', 'string', 'numbers[6]', 'rows[6]', ...")
      .def_readonly("default", &KeyInfo::fallback, "the default as text ('' = none: required or absent)")
      .def_readonly("allowed", &KeyInfo::allowed, "the allowed values as text")
      .def_readonly("doc", &KeyInfo::doc, "what it means, with its unit")
      .def_readonly("models", &KeyInfo::models, "'planar', 'spatial', or '' for both")
      .def("__repr__", [](const KeyInfo& k) { return "ConfigKey([" + k.section + "] " + k.key + ")"; });
  m.def("config_schema", &schema,
        "Every key of every config section: type, default, allowed values and meaning (docs/configuration.md).");

  py::class_<ControllerGains>(m, "ControllerGains", "The planar controller's constants (control/settings.hpp).")
      .def(py::init<>(), "The defaults: the paper's gains (Section V), as a config without [control] gives.")
      .def_property_readonly("Kp", [](const ControllerGains& g) { return vec(g.Kp); }, doc("control", "Kp").c_str())
      .def_readonly("kv", &ControllerGains::kv, doc("control", "kv").c_str())
      .def_property_readonly("ku", [](const ControllerGains& g) { return vec(g.ku); }, doc("control", "ku").c_str())
      .def_property_readonly("km", [](const ControllerGains& g) { return vec(g.km); }, doc("control", "km").c_str())
      .def_readonly("c_phi", &ControllerGains::c_phi, doc("control", "c_phi").c_str())
      .def_readonly("u_lim", &ControllerGains::u_lim, doc("control", "u_lim").c_str())
      .def_property_readonly("redundancy", [](const ControllerGains& g) { return std::string(to_string(g.redundancy)); },
                             doc("control", "redundancy").c_str())
      .def_readonly("scale_redundant", &ControllerGains::scale_redundant, doc("control", "scale_redundant").c_str())
      .def_readonly("joint_limit", &ControllerGains::joint_limit, doc("robot", "joint_limit").c_str())
      .def_readonly("limit_margin", &ControllerGains::limit_margin, doc("control", "limit_margin").c_str())
      .def_readonly("limit_gain", &ControllerGains::limit_gain, doc("control", "limit_gain").c_str())
      .def_property_readonly("constraint", [](const ControllerGains& g) { return std::string(to_string(g.constraint)); },
                             "eq. (20) past u_lim: 'stop' (the paper) or 'scale'")
      .def_readonly("catch_up", &ControllerGains::catch_up, "scale: catch-up gain of the reference time [1/s]")
      .def_readonly("max_rate", &ControllerGains::max_rate, "scale: the fastest rate of the reference time");

  // The 3D gains live in snakecpp._core.spatial with the rest of the 3D model, but are bound here, before
  // [control] which holds them: a signature can only name a type bound before it.
  {
    using snakecpp::spatial::SpatialGains;
    py::module_ spatial_module = m.attr("spatial");
    py::class_<SpatialGains>(spatial_module, "SpatialGains", "Gains of eq. (9)-(20) for the 3D model.")
        .def(py::init<>(),
             "The defaults of control/settings.hpp (K_p 4 [1/s] on all 12, k_v 2, k_u (0.6, 0, 0), k_m (0, 1), "
             "c_phi pi/4 [rad], u_lim 4 [rad/s], constraint 'stop'); the fields are writable, validate() checks them.")
        .def_property(
            "Kp", [](const SpatialGains& g) { return Eigen::VectorXd(g.Kp); },
            [](SpatialGains& g, ArrayLike v) { g.Kp = to_vector<Vector12<double>>(v, "Kp", 12); },
            "diagonal of K_p, 12 values [1/s] (one per entry of w_bar)")
        .def_readwrite("kv", &SpatialGains::kv, doc("control", "kv").c_str())
        .def_property(
            "ku", [](const SpatialGains& g) { return Eigen::Vector3d(g.ku); },
            [](SpatialGains& g, ArrayLike v) { g.ku = to_vector<Vector3<double>>(v, "ku", 3); },
            doc("control", "ku").c_str())
        .def_property(
            "km", [](const SpatialGains& g) { return Eigen::Vector2d(g.km); },
            [](SpatialGains& g, ArrayLike v) { g.km = to_vector<Vector2<double>>(v, "km", 2); },
            doc("control", "km").c_str())
        .def_readwrite("c_phi", &SpatialGains::c_phi, "c_phi of eq. (13) [rad], for every joint of phi_bar")
        .def_readwrite("u_lim", &SpatialGains::u_lim, doc("control", "u_lim").c_str())
        .def_readwrite("fd_step", &SpatialGains::fd_step,
                       "step of the central differences of dA_bar, dB_bar [rad], in (0, 1e-3]")
        .def_property(
            "constraint", [](const SpatialGains& g) { return std::string(to_string(g.constraint)); },
            [](SpatialGains& g, const std::string& v) {
              if (v != "stop" && v != "scale")
                throw py::value_error("constraint = '" + v + "' is not allowed: need 'stop' or 'scale'");
              g.constraint = v == "scale" ? InputConstraint::scale : InputConstraint::stop;
            },
            "eq. (20) past u_lim: 'stop' (the paper) or 'scale'")
        .def_readwrite("catch_up", &SpatialGains::catch_up, "scale: catch-up gain of the reference time [1/s]")
        .def_readwrite("max_rate", &SpatialGains::max_rate, "scale: the fastest rate of the reference time")
        .def("validate", &SpatialGains::validate,
             "Raises ValueError naming the first gain out of range.");
  }

  py::class_<Robot>(m, "RobotSection",
                          "[robot] of a Config, read-only: the chain's size, joint limit and masses "
                          "(docs/configuration.md).")
      .def_readonly("n", &Robot::n, doc("robot", "n").c_str())
      .def_readonly("link_length", &Robot::link_length, doc("robot", "link_length").c_str())
      .def_readonly("joint_limit", &Robot::joint_limit, doc("robot", "joint_limit").c_str())
      .def_property_readonly("link_mass", [](const Robot& r) { return r.mass.link_mass; },
                             doc("robot", "link_mass").c_str())
      .def_property_readonly("wheel_mass", [](const Robot& r) { return r.mass.wheel_mass; },
                             doc("robot", "wheel_mass").c_str())
      .def_property_readonly("wheel_track", [](const Robot& r) { return r.mass.wheel_track; },
                             doc("robot", "wheel_track").c_str());

  py::class_<Control>(m, "ControlSection",
                            "[control] of a Config, read-only: the second control point, the timing (dt, t_sigma), "
                            "the mode selection and the gains (docs/configuration.md).")
      .def_readonly("wheel", &Control::wheel, doc("control", "wheel").c_str())
      .def_readonly("dt", &Control::dt, doc("control", "dt").c_str())
      .def_readonly("t_sigma", &Control::t_sigma, doc("control", "t_sigma").c_str())
      .def_readonly("reselect_on_stop", &Control::reselect_on_stop, doc("control", "reselect_on_stop").c_str())
      .def_property_readonly("selection", [](const Control& c) { return std::string(to_string(c.selection)); },
                             "'in_cycle' or 'thread': where the mode selection runs (control/loop.hpp)")
      .def_readonly("horizon", &Control::horizon, doc("control", "horizon").c_str())
      .def_readonly("duration", &Control::duration, doc("control", "duration").c_str())
      .def_readonly("gains", &Control::gains, "the planar controller's constants (a ControllerGains)")
      .def_readonly("spatial_gains", &Control::spatial_gains, "the 3D controller's constants (a [spatial] config)");

  py::class_<Target>(m, "TargetSection",
                           "[target] of a Config, read-only: the target w_d(t), a segment of eq. (21) or "
                           "waypoints (docs/configuration.md).")
      .def_readonly("type", &Target::type, doc("target", "type").c_str())
      .def_readonly("w_e", &Target::w_e, doc("target", "w_e").c_str())
      .def_readonly("t_end", &Target::t_end, doc("target", "t_end").c_str())
      .def_readonly("times", &Target::times, doc("target", "times").c_str())
      .def_readonly("points", &Target::points, doc("target", "points").c_str())
      .def_readonly("relative", &Target::relative, doc("target", "relative").c_str())
      .def_readonly("handle_height", &Target::handle_height, doc("target", "handle_height").c_str())
      .def_readonly("grip_time", &Target::grip_time, doc("target", "grip_time").c_str())
      .def_readonly("distance", &Target::distance, doc("target", "distance").c_str());

  py::class_<Spatial>(m, "SpatialSection",
                            "[spatial] of a Config, read-only: the 3D model's raised joints and initial pitch "
                            "(its presence makes a config 3D; docs/configuration.md).")
      .def_readonly("n_h", &Spatial::n_h, doc("spatial", "n_h").c_str())
      .def_readonly("n_t", &Spatial::n_t, doc("spatial", "n_t").c_str())
      .def_readonly("pitch", &Spatial::pitch, doc("spatial", "pitch").c_str())
      .def_readonly("middle", &Spatial::middle, doc("spatial", "middle").c_str());

  py::class_<Engine>(m, "EngineSection", "[engine]: the engine and what the MuJoCo bench adds to the model.")
      .def(py::init<>(), "The defaults, as a config without [engine] gives (the kinematic engine).")
      .def_readonly("type", &Engine::type, doc("engine", "type").c_str())
      .def_readonly("link_length_error", &Engine::link_length_error, doc("engine", "link_length_error").c_str())
      .def_readonly("friction_scale", &Engine::friction_scale, doc("engine", "friction_scale").c_str())
      .def_readonly("mass_scale", &Engine::mass_scale, doc("engine", "mass_scale").c_str())
      .def_readonly("timestep", &Engine::timestep, doc("engine", "timestep").c_str())
      .def_readonly("settle", &Engine::settle, doc("engine", "settle").c_str())
      .def_readonly("lift_angle", &Engine::lift_angle, doc("engine", "lift_angle").c_str())
      .def_readonly("friction", &Engine::friction, doc("engine", "friction").c_str())
      .def_readonly("wheel_radius", &Engine::wheel_radius, doc("engine", "wheel_radius").c_str())
      .def_readonly("stall_torque", &Engine::stall_torque, doc("engine", "stall_torque").c_str())
      .def_readonly("pitch_hinge_limit", &Engine::pitch_hinge_limit, doc("engine", "pitch_hinge_limit").c_str())
      .def_readonly("pitch_kp", &Engine::pitch_kp, doc("engine", "pitch_kp").c_str())
      .def_readonly("pitch_kv", &Engine::pitch_kv, doc("engine", "pitch_kv").c_str())
      .def_readonly("frames_every", &Engine::frames_every, doc("engine", "frames_every").c_str())
      .def_readonly("frame_width", &Engine::frame_width, doc("engine", "frame_width").c_str())
      .def_readonly("frame_height", &Engine::frame_height, doc("engine", "frame_height").c_str())
      .def_readonly("frame_camera", &Engine::frame_camera, doc("engine", "frame_camera").c_str())
      .def_readonly("lift_hold", &Engine::lift_hold, doc("engine", "lift_hold").c_str())
      .def_readonly("pitch_rate", &Engine::pitch_rate, doc("engine", "pitch_rate").c_str())
      .def_readonly("tail_feedback", &Engine::tail_feedback, doc("engine", "tail_feedback").c_str());

  py::class_<Modes>(m, "ModesSection",
                    "[modes] of a Config, read-only: the support condition and the set-down at a switch (the "
                    "candidates' rules go to the loop; docs/configuration.md).")
      .def_readonly("min_support_margin", &Modes::min_support_margin, doc("modes", "min_support_margin").c_str())
      .def_readonly("support_margin_predict", &Modes::support_margin_predict,
                    doc("modes", "support_margin_predict").c_str())
      .def_readonly("set_down", &Modes::set_down, doc("modes", "set_down").c_str());

  py::class_<Object>(m, "ObjectSection", "[object]: the caged cylinder (planar) or the cart (3D) of the MuJoCo bench.")
      .def(py::init<>(), "The defaults, as a config without [object] gives (present = False).")
      .def_readonly("present", &Object::present, "the config has an [object] table")
      .def_readonly("radius", &Object::radius, doc("object", "radius").c_str())
      .def_readonly("mass", &Object::mass, doc("object", "mass").c_str())
      .def_readonly("height", &Object::height, doc("object", "height").c_str())
      .def_readonly("friction", &Object::friction, doc("object", "friction").c_str())
      .def_readonly("x", &Object::x, doc("object", "x").c_str())
      .def_readonly("y", &Object::y, doc("object", "y").c_str())
      .def_readonly("place", &Object::place, doc("object", "place").c_str())
      .def_readonly("gap", &Object::gap, doc("object", "gap").c_str())
      .def_readonly("handle_radius", &Object::handle_radius, doc("object", "handle_radius").c_str())
      .def_readonly("wheel_radius", &Object::wheel_radius, doc("object", "wheel_radius").c_str())
      .def_readonly("length", &Object::length, doc("object", "length").c_str())
      .def_readonly("wheel_frictionloss", &Object::wheel_frictionloss, doc("object", "wheel_frictionloss").c_str())
      .def_readonly("tail_reach", &Object::tail_reach, doc("object", "tail_reach").c_str())
      .def_readonly("clearance", &Object::clearance, doc("object", "clearance").c_str());

  py::class_<mocap::MocapConfig>(m, "MocapSection",
                                       "[mocap] of a Config, read-only: where the head pose comes from, and the "
                                       "simulated capture's noise, latency and rate (docs/configuration.md).")
      .def_readonly("source", &mocap::MocapConfig::source, doc("mocap", "source").c_str())
      .def_readonly("latency", &mocap::MocapConfig::latency, doc("mocap", "latency").c_str())
      .def_readonly("rate", &mocap::MocapConfig::rate, doc("mocap", "rate").c_str())
      .def_readonly("seed", &mocap::MocapConfig::seed, doc("mocap", "seed").c_str())
      .def("position_noise", [](const mocap::MocapConfig& c, const std::string& e) { return c.position_noise(e); },
           py::arg("engine"), "noise_position, or the engine's default where it is absent [m]")
      .def("angle_noise", [](const mocap::MocapConfig& c, const std::string& e) { return c.angle_noise(e); },
           py::arg("engine"), "noise_yaw, or the engine's default where it is absent [rad]");

  py::class_<Config>(m, "Config", "A parsed, checked configuration (docs/configuration.md lists every key).")
      .def_readonly("robot", &Config::robot, "[robot] (a RobotSection)")
      .def_readonly("control", &Config::control, "[control] (a ControlSection)")
      .def_readonly("target", &Config::target, "[target] (a TargetSection)")
      .def_property_readonly("spatial", [](const Config& c) -> py::object {
        return c.spatial ? py::cast(*c.spatial) : py::none();
      }, "[spatial], or None for a planar config")
      .def_readonly("modes", &Config::modes, "[modes] (a ModesSection)")
      .def_readonly("engine", &Config::engine, "[engine] (a EngineSection)")
      .def_readonly("object", &Config::object, "[object] (a ObjectSection)")
      .def_readonly("mocap", &Config::mocap, "[mocap] (a MocapSection)")
      .def_property_readonly("is_spatial", &Config::is_spatial, "a config of the 3D model (it has [spatial])")
      .def_property_readonly("n", [](const Config& c) { return c.robot.n; }, "[robot] n")
      .def_property_readonly("link_length", [](const Config& c) { return c.robot.link_length; }, "[robot] link_length [m]")
      .def_property_readonly("joint_limit", [](const Config& c) { return c.robot.joint_limit; }, "[robot] joint_limit [rad]")
      .def_property_readonly("wheel", &Config::wheel, "the second control point's wheel, resolved (-1 -> n - 1)")
      .def_property_readonly("dt", [](const Config& c) { return c.control.dt; }, "[control] dt [s]")
      .def_property_readonly("t_sigma", [](const Config& c) { return c.control.t_sigma; }, "[control] t_sigma [s]")
      .def_property_readonly("duration", &Config::duration, "experiment length [s]")
      .def_property_readonly("steps", &Config::steps, "control steps of the experiment")
      .def_property_readonly("source", [](const Config& c) { return c.source; }, "the file it came from")
      .def_property_readonly("initial_head", [](const Config& c) { return c.initial.head; }, "[initial] head")
      .def_property_readonly("initial_phi", [](const Config& c) { return c.initial.phi; }, "[initial] phi [rad]")
      .def_property_readonly("substeps", [](const Config& c) { return c.sim.substeps; }, "[sim] substeps")
      .def("to_toml", [](const Config& c) {
        std::ostringstream s;
        s << c.document;
        return s.str();
      }, "The merged document (includes and overrides applied) as TOML: the run reproduces from it alone.")
      .def("with_overrides", [](const Config& c, py::handle overrides) {
        std::ostringstream s;
        s << c.document;
        return parse(s.str(), c.source, to_overrides(overrides));
      }, py::arg("overrides"),
         "A new Config: this one's document with dotted-key overrides applied ({\"control.kv\": 0.5} or "
         "[\"control.kv=0.5\"], as `snakecpp simulate --set`), checked again; ValueError names a bad key. This "
         "Config is left as it is.")
      .def_static("from_dict", [](const py::dict& d) {
        // A nested dict is the TOML document's shape ({"control": {"kv": 0.5}}): each leaf becomes the dotted-key
        // override section.key = value on an empty document, so the schema's checks and messages are the file's.
        std::vector<std::pair<std::string, std::string>> overrides;
        for (const auto& [section, table] : d) {
          const std::string name = py::str(section).cast<std::string>();
          if (!py::isinstance<py::dict>(table))
            throw std::invalid_argument("Config.from_dict: [" + name + "] must be a dict of keys (a TOML table), got " +
                                        py::str(py::type::handle_of(table)).cast<std::string>());
          for (const auto& [key, value] : table.cast<py::dict>()) {
            const std::string dotted = name + "." + py::str(key).cast<std::string>();
            overrides.emplace_back(dotted, toml_text(value, dotted));
          }
        }
        return parse("", "<dict>", overrides);
      }, py::arg("tables"),
         "A Config from a dict shaped like the TOML file ({\"control\": {\"kv\": 0.5}, \"target\": {...}}): the "
         "same schema, defaults and errors as a file. `include` is not available here.");

  m.def(
      "load_config",
      [](const std::string& path, py::handle overrides) { return load_file(path, to_overrides(overrides)); },
      py::arg("path"), py::arg("overrides") = py::none(),
      "Reads and checks a config file; ValueError names a bad key and its range. overrides: {\"section.key\": "
      "value} or [\"section.key=value\"], applied before the check.");
  m.def(
      "parse_config",
      [](const std::string& text, const std::string& source, py::handle overrides) {
        return parse(text, source, to_overrides(overrides));
      },
      py::arg("text"), py::arg("source") = "", py::arg("overrides") = py::none(), "Parses config TOML text.");
}

}  // namespace snakecpp::python
