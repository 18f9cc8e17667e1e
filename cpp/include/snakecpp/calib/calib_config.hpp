#pragma once
/// \file calib/calib_config.hpp
/// The [mocap] and [calibration] sections of the snakecpp config, as the calibration reads them.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("robot.toml");
///     auto mocap = snakecpp::calib::read_mocap_config(cfg);          // [mocap]: axes and rigid body names
///     auto cal = snakecpp::calib::read_calibration_config(cfg);      // [calibration]: initial guess, gauge, holds
///
///     [mocap]
///     up_axis = "y"            # Motive's default is Y-up; "z" for Z-up exports
///     head_body = "head"       # rigid body names as in the Motive take
///     tail_body = "tail"
///     source = "simulated"     # snake-controller's head pose source; stale_timeout, noise_*, seed, freeze_at
///                              # belong to it too (docs/firmware.md)
///
///     [calibration]
///     link_length = 0.0685     # initial guess (default: [robot] link_length)
///     yaw_offsets = [0, ...]   # n values [rad], true angle = reading + offset (default zeros)
///     head_body = [0, 0, 0]    # (dx, dy, dyaw) of the head rigid body in the head link frame [m, m, rad]
///     tail_body = [0, 0, 0]    # (dx, dy, dyaw) of the tail rigid body in the tail wheel frame
///     head_gauge = "head_body_yaw"   # which parameter fixes the head gauge: "head_body_yaw" or "first_offset"
///     tail_gauge = "tail_body_yaw"   # likewise at the tail: "tail_body_yaw" or "last_offset"
///     hold = ["link_length", "yaw_offsets[3]", "tail_body[1]"]   # held at their initial values
///
/// The output of a calibration (`calib.toml`) is itself a [calibration] table with the same keys plus the
/// `_sigma` keys and statistics, so a config that includes it parses here too (the results become the initial
/// guess of the next run). See docs/calibration.md for every key.
///
/// \warning The data cannot separate the head rigid body's yaw from the first yaw offset, nor the tail rigid
/// body's yaw from the last yaw offset (docs/calibration.md, "Gauge"): whichever the gauge holds stays at its
/// configured value, so that value must be right (e.g. the rigid body was created aligned with the head link).
#include <cmath>
#include <string>
#include <vector>

#include "snakecpp/angles.hpp"
#include "snakecpp/config/config.hpp"
#include "snakecpp/config/table_reader.hpp"

namespace snakecpp::calib {

using config::Range;
using config::TableReader;

/// [mocap]: how to read the motion-capture export.
struct MocapConfig {
  std::string up_axis = "y";        ///< "y" (Motive default: floor x = X, y = -Z, yaw about +Y) or "z" (x = X, y = Y)
  std::string head_body = "head";   ///< name of the head rigid body in the take
  std::string tail_body = "tail";   ///< name of the tail rigid body in the take
  // The head pose source of `snake-controller` (docs/firmware.md, "[mocap]"):
  std::string source = "simulated"; ///< "simulated": the kinematic simulator driven by the measured joints;
                                    ///< "udp": a pose stream (firmware/udp_pose.hpp, docs/firmware.md)
  double stale_timeout = 0.1;       ///< a pose older than this stops the loop (exit 8) [s]
  double noise_position = 0.0;      ///< simulated source: Gaussian noise on x_h, y_h [m]
  double noise_yaw = 0.0;           ///< simulated source: Gaussian noise on theta_h [rad]
  int seed = 1;                     ///< simulated source: noise seed
  double freeze_at = -1.0;          ///< simulated source: stops updating at this time (fault test) [s]; -1 never
  std::string udp_address = "0.0.0.0";  ///< udp source: local IPv4 address to listen on
  int udp_port = 9870;              ///< udp source: local UDP port
  double startup_timeout = 2.0;     ///< udp source: wait this long for the first pose before refusing (exit 14) [s]
  int max_rejected = 100;           ///< udp source: rejected datagrams (malformed, out of order) that stop the loop
                                    ///< (exit 14); 0 = never stop, only count
};

/// [calibration]: the unknowns' initial values, what is held, bounds, noise model and solver settings.
struct CalibrationConfig {
  double link_length = 0.0685;            ///< initial link length l [m] (default: [robot] link_length)
  std::vector<double> yaw_offsets;        ///< initial yaw offsets, n values [rad]
  std::vector<double> head_body = {0, 0, 0};  ///< initial (dx, dy, dyaw) of the head body in the head link frame
  std::vector<double> tail_body = {0, 0, 0};  ///< initial (dx, dy, dyaw) of the tail body in the tail wheel frame
  std::string head_gauge = "head_body_yaw";   ///< "head_body_yaw" or "first_offset": held to fix the head gauge
  std::string tail_gauge = "tail_body_yaw";   ///< "tail_body_yaw" or "last_offset": held to fix the tail gauge
  std::vector<std::string> hold;              ///< further parameters held at their initial values
  std::vector<double> link_length_bounds;     ///< [lo, hi] for l [m] (default: 0.5 and 1.5 times the initial l)
  double yaw_offset_bound = 0.5;              ///< |yaw offset| <= this [rad]
  double body_position_bound = 0.5;           ///< |dx|, |dy| of both rigid bodies <= this [m]
  double sigma_position = 0.001;              ///< mocap position noise, per axis [m]
  double sigma_yaw = 0.1 * kPi<double> / 180; ///< mocap yaw noise [rad]
  double encoder_resolution = 2 * kPi<double> / 4096;  ///< joint reading step [rad] (XH430: 4096 per turn)
  std::string loss = "huber";                 ///< robust loss: "huber", "cauchy" or "none"
  double loss_scale = 3.0;                    ///< loss threshold in units of the whitened residual norm
  std::string align = "joints";               ///< residuals at joint samples ("joints") or mocap frames ("mocap")
  double max_joint_gap = 0.1;                 ///< align = "mocap": largest joint-log gap to interpolate over [s]
  double time_offset = 0.0;                   ///< added to the joint log's t to put it on the mocap clock [s]
  double max_pitch = 0.2;                     ///< samples with any |pitch joint| above this are dropped [rad]
  int min_frames = 100;                       ///< fewest usable samples
  int max_iterations = 200;                   ///< solver iterations
  std::string sigma_scale = "chi2";           ///< "chi2": sigma *= sqrt(max(1, reduced chi^2)); "none"
};

/// Reads [mocap] (absent: defaults). Unknown keys are errors.
inline MocapConfig read_mocap_config(const config::Config& cfg) {
  MocapConfig m;
  TableReader r(cfg.document, "mocap");
  m.up_axis = r.string("up_axis", m.up_axis, {"y", "z"});
  m.head_body = r.string("head_body", m.head_body);
  m.tail_body = r.string("tail_body", m.tail_body);
  m.source = r.string("source", m.source, {"simulated", "udp"});
  m.stale_timeout = r.number("stale_timeout", m.stale_timeout, Range::open_closed(0, 10));
  m.noise_position = r.number("noise_position", m.noise_position, Range::closed(0, 1));
  m.noise_yaw = r.number("noise_yaw", m.noise_yaw, Range::closed(0, 1));
  m.seed = r.integer("seed", m.seed, 0, 2147483647);
  m.freeze_at = r.number("freeze_at", m.freeze_at, Range::any());
  if (m.freeze_at != -1.0 && !(m.freeze_at >= 0)) r.fail("[mocap] freeze_at must be >= 0 (or -1: never)");
  m.udp_address = r.string("udp_address", m.udp_address);
  m.udp_port = r.integer("udp_port", m.udp_port, 1, 65535);
  m.startup_timeout = r.number("startup_timeout", m.startup_timeout, Range::open_closed(0, 60));
  m.max_rejected = r.integer("max_rejected", m.max_rejected, 0, 1000000000);
  r.finish();
  if (m.head_body.empty() || m.tail_body.empty()) r.fail("[mocap] head_body and tail_body must not be empty");
  if (m.head_body == m.tail_body) r.fail("[mocap] head_body and tail_body must name different rigid bodies");
  return m;
}

/// The names `hold` accepts for a robot with n wheels: "link_length", "yaw_offsets", "yaw_offsets[i]",
/// "head_body", "head_body[i]", "tail_body", "tail_body[i]".
inline bool valid_hold_name(const std::string& s, int n) {
  if (s == "link_length" || s == "yaw_offsets" || s == "head_body" || s == "tail_body") return true;
  for (const std::string base : {"yaw_offsets", "head_body", "tail_body"}) {
    const int size = base == "yaw_offsets" ? n : 3;
    for (int i = 0; i < size; ++i)
      if (s == base + "[" + std::to_string(i) + "]") return true;
  }
  return false;
}

/// Reads [calibration] (absent: defaults) for the robot of `cfg`. Unknown keys are errors.
inline CalibrationConfig read_calibration_config(const config::Config& cfg) {
  const int n = cfg.robot.n;
  CalibrationConfig c;
  // `hold` is an array of strings, which TableReader has no getter for: read it here and hand TableReader a copy
  // of the table without it, so that finish() still rejects every other unknown key.
  toml::table doc;
  if (const toml::node* node = cfg.document.get("calibration")) {
    if (!node->is_table()) TableReader::fail("[calibration] must be a table");
    toml::table t = *node->as_table();
    if (const toml::node* h = t.get("hold")) {
      const toml::array* a = h->as_array();
      if (!a) TableReader::fail("[calibration] hold must be an array of parameter names");
      for (size_t i = 0; i < a->size(); ++i) {
        auto s = a->get(i)->value<std::string>();
        if (!s || !valid_hold_name(*s, n))
          TableReader::fail("[calibration] hold[" + std::to_string(i) +
                            "] must be one of link_length, yaw_offsets, yaw_offsets[0.." + std::to_string(n - 1) +
                            "], head_body, head_body[0..2], tail_body, tail_body[0..2]");
        c.hold.push_back(*s);
      }
      t.erase("hold");
    }
    doc.insert("calibration", std::move(t));
  }
  TableReader r(doc, "calibration");
  c.link_length = r.number("link_length", cfg.robot.link_length, Range::open_closed(0, 10));
  c.yaw_offsets = r.numbers("yaw_offsets", std::vector<double>(n, 0.0), n, Range::closed(-kPi<double>, kPi<double>));
  c.head_body = r.numbers("head_body", c.head_body, 3, Range::any());
  c.tail_body = r.numbers("tail_body", c.tail_body, 3, Range::any());
  c.head_gauge = r.string("head_gauge", c.head_gauge, {"head_body_yaw", "first_offset"});
  c.tail_gauge = r.string("tail_gauge", c.tail_gauge, {"tail_body_yaw", "last_offset"});
  c.link_length_bounds = r.numbers("link_length_bounds", {0.5 * c.link_length, 1.5 * c.link_length}, 2,
                                   Range::open_closed(0, 10));
  if (!(c.link_length_bounds[0] < c.link_length_bounds[1]) || c.link_length < c.link_length_bounds[0] ||
      c.link_length > c.link_length_bounds[1])
    r.fail("[calibration] link_length_bounds = [lo, hi] must have lo < hi and contain link_length");
  c.yaw_offset_bound = r.number("yaw_offset_bound", c.yaw_offset_bound, Range::open_closed(0, kPi<double>));
  c.body_position_bound = r.number("body_position_bound", c.body_position_bound, Range::open_closed(0, 10));
  for (int i = 0; i < n; ++i)
    if (std::abs(c.yaw_offsets[i]) > c.yaw_offset_bound)
      r.fail("[calibration] yaw_offsets[" + std::to_string(i) + "] is beyond yaw_offset_bound = " +
             std::to_string(c.yaw_offset_bound));
  for (int i = 0; i < 2; ++i)
    if (std::abs(c.head_body[i]) > c.body_position_bound || std::abs(c.tail_body[i]) > c.body_position_bound)
      r.fail("[calibration] head_body / tail_body position [" + std::to_string(i) +
             "] is beyond body_position_bound = " + std::to_string(c.body_position_bound));
  c.sigma_position = r.number("sigma_position", c.sigma_position, Range::open_closed(0, 1));
  c.sigma_yaw = r.number("sigma_yaw", c.sigma_yaw, Range::open_closed(0, 1));
  c.encoder_resolution = r.number("encoder_resolution", c.encoder_resolution, Range::closed(0, 0.1));
  c.loss = r.string("loss", c.loss, {"huber", "cauchy", "none"});
  c.loss_scale = r.number("loss_scale", c.loss_scale, Range::open_closed(0, 1e6));
  c.align = r.string("align", c.align, {"joints", "mocap"});
  c.max_joint_gap = r.number("max_joint_gap", c.max_joint_gap, Range::open_closed(0, 10));
  c.time_offset = r.number("time_offset", c.time_offset, Range::any());
  c.max_pitch = r.number("max_pitch", c.max_pitch, Range::open_closed(0, kPi<double>));
  c.min_frames = r.integer("min_frames", c.min_frames, 10, 100000000);
  c.max_iterations = r.integer("max_iterations", c.max_iterations, 1, 100000);
  c.sigma_scale = r.string("sigma_scale", c.sigma_scale, {"chi2", "none"});
  // The statistics that a calibration writes (calib.toml) are accepted and ignored, so that a config can include
  // a previous result. They are checked for type only.
  (void)r.number("link_length_sigma", 0, Range::non_negative());
  (void)r.numbers("yaw_offsets_sigma", {}, n, Range::non_negative());
  (void)r.numbers("head_body_sigma", {}, 3, Range::non_negative());
  (void)r.numbers("tail_body_sigma", {}, 3, Range::non_negative());
  (void)r.number("residual_rms_position", 0, Range::non_negative());
  (void)r.number("residual_rms_yaw", 0, Range::non_negative());
  (void)r.number("residual_rms_position_initial", 0, Range::non_negative());
  (void)r.number("residual_rms_yaw_initial", 0, Range::non_negative());
  (void)r.number("reduced_chi2", 0, Range::non_negative());
  (void)r.integer("frames_used", 0, 0, 2147483647);
  (void)r.integer("frames_dropped", 0, 0, 2147483647);
  r.finish();
  return c;
}

}  // namespace snakecpp::calib
