// Bindings of calib/: the Motive and joint log readers, the aligned samples and the Ceres calibration.
// Errors in the inputs raise ValueError naming the file, line and problem; a fit that cannot run raises
// ValueError too (CalibrationError derives from std::invalid_argument).
#include <sstream>

#include "common.hpp"
#include "snakecpp/calib/calibration.hpp"

namespace snakecpp::python {

namespace {

py::dict track_dict(const calib::PlanarTrack& t) {
  py::dict d;
  d["name"] = t.name;
  d["x"] = py::array_t<double>(t.x.size(), t.x.data());
  d["y"] = py::array_t<double>(t.y.size(), t.y.data());
  d["yaw"] = py::array_t<double>(t.yaw.size(), t.yaw.data());
  py::array_t<bool> valid(t.valid.size());
  for (size_t k = 0; k < t.valid.size(); ++k) valid.mutable_at(k) = t.valid[k] != 0;
  d["valid"] = valid;
  return d;
}

py::dict params_dict(const calib::Parameters& p) {
  py::dict d;
  d["link_length"] = p.link_length;
  d["yaw_offsets"] = py::array_t<double>(p.yaw_offsets.size(), p.yaw_offsets.data());
  d["head_body"] = Eigen::Vector3d(p.head_body);
  d["tail_body"] = Eigen::Vector3d(p.tail_body);
  return d;
}

py::dict samples_dict(const std::vector<calib::Sample>& s, int n) {
  const py::ssize_t N = static_cast<py::ssize_t>(s.size());
  py::array_t<double> t(N), reading({N, static_cast<py::ssize_t>(n)}), measured({N, py::ssize_t(3)}),
      ms(N), js(N), W({N, py::ssize_t(3), py::ssize_t(3)});
  for (py::ssize_t k = 0; k < N; ++k) {
    t.mutable_at(k) = s[k].t;
    for (int i = 0; i < n; ++i) reading.mutable_at(k, i) = s[k].reading(i);
    for (int r = 0; r < 3; ++r) {
      measured.mutable_at(k, r) = s[k].measured(r);
      for (int c = 0; c < 3; ++c) W.mutable_at(k, r, c) = s[k].sqrt_information(r, c);
    }
    ms.mutable_at(k) = s[k].mocap_variance_scale;
    js.mutable_at(k) = s[k].joint_variance_scale;
  }
  py::dict d;
  d["t"] = t;
  d["reading"] = reading;
  d["measured"] = measured;
  d["mocap_variance_scale"] = ms;
  d["joint_variance_scale"] = js;
  d["sqrt_information"] = W;
  return d;
}

py::dict config_dict(const calib::CalibrationConfig& c) {
  py::dict d;
  d["link_length"] = c.link_length;
  d["yaw_offsets"] = c.yaw_offsets;
  d["head_body"] = c.head_body;
  d["tail_body"] = c.tail_body;
  d["head_gauge"] = c.head_gauge;
  d["tail_gauge"] = c.tail_gauge;
  d["hold"] = c.hold;
  d["link_length_bounds"] = c.link_length_bounds;
  d["yaw_offset_bound"] = c.yaw_offset_bound;
  d["body_position_bound"] = c.body_position_bound;
  d["sigma_position"] = c.sigma_position;
  d["sigma_yaw"] = c.sigma_yaw;
  d["encoder_resolution"] = c.encoder_resolution;
  d["loss"] = c.loss;
  d["loss_scale"] = c.loss_scale;
  d["align"] = c.align;
  d["min_frames"] = c.min_frames;
  d["sigma_scale"] = c.sigma_scale;
  return d;
}

}  // namespace

void bind_calib(py::module_& parent) {
  py::module_ m = parent.def_submodule("calib", "Calibration: Motive / joint log readers and the Ceres fit.");
  m.def(
      "read_motive_csv",
      [](const std::string& path, const std::string& up_axis, const std::string& head_body,
         const std::string& tail_body) {
        mocap::MocapConfig mc;
        if (up_axis != "y" && up_axis != "z")
          throw std::invalid_argument("up_axis = \"" + up_axis + "\" is not allowed: need \"y\" or \"z\"");
        mc.up_axis = up_axis;
        mc.head_body = head_body;
        mc.tail_body = tail_body;
        const auto take = calib::read_motive_csv(path, mc);
        py::dict d;
        d["meta"] = take.meta;
        d["format_version"] = take.format_version;
        d["frame_rate"] = take.frame_rate;
        d["length_units"] = take.length_units;
        d["time"] = py::array_t<double>(take.time.size(), take.time.data());
        d["rigid_bodies"] = take.rigid_bodies;
        d["head"] = track_dict(take.head);
        d["tail"] = track_dict(take.tail);
        return d;
      },
      py::arg("path"), py::arg("up_axis") = "y", py::arg("head_body") = "head", py::arg("tail_body") = "tail",
      "Reads a Motive CSV export: {'time', 'head': {'x','y','yaw','valid'}, 'tail': {...}, 'meta', ...} in metres "
      "and radians on the floor plane.");

  m.def(
      "read_joint_log",
      [](const std::string& path, int n) {
        if (n < 4 || n > kMaxWheels)
          throw std::invalid_argument("n = " + std::to_string(n) + " is out of range: need 4 <= n <= " +
                                      std::to_string(kMaxWheels));
        const auto log = calib::read_joint_log(path, n);
        const py::ssize_t N = static_cast<py::ssize_t>(log.t.size());
        py::array_t<double> yaw({N, static_cast<py::ssize_t>(n)});
        for (py::ssize_t k = 0; k < N; ++k)
          for (int i = 0; i < n; ++i) yaw.mutable_at(k, i) = log.yaw[k][i];
        py::dict d;
        d["t"] = py::array_t<double>(log.t.size(), log.t.data());
        d["yaw"] = yaw;
        d["max_abs_pitch"] = py::array_t<double>(log.max_abs_pitch.size(), log.max_abs_pitch.data());
        d["layout"] = log.layout;
        d["skipped"] = log.skipped;
        return d;
      },
      py::arg("path"), py::arg("n"), "Reads a joint log (t, joint_1..joint_{2n-1} or phi_0..phi_{n-1}): {'t', 'yaw'}.");

  m.def(
      "calibration_samples",
      [](const std::string& config_path, const std::string& mocap, const std::string& joints) {
        const auto cfg = config::load_file(config_path);
        const auto& mc = cfg.mocap;
        const auto& cal = cfg.calibration;
        const int n = cfg.robot.n;
        auto al = calib::align_samples(calib::read_motive_csv(mocap, mc), calib::read_joint_log(joints, n), cal, n);
        calib::Parameters p;
        p.link_length = cal.link_length;
        p.yaw_offsets = cal.yaw_offsets;
        p.head_body << cal.head_body[0], cal.head_body[1], cal.head_body[2];
        p.tail_body << cal.tail_body[0], cal.tail_body[1], cal.tail_body[2];
        calib::update_whitening(al.samples, p, cal);
        py::dict d = samples_dict(al.samples, n);
        d["n"] = n;
        d["config"] = config_dict(cal);
        d["held"] = calib::held_parameters(cal, n);
        d["candidates"] = al.candidates;
        return d;
      },
      py::arg("config"), py::arg("mocap"), py::arg("joints"),
      "The aligned samples of a take (reading, measured relative pose, variance scales, whitening at the initial "
      "guess) and the [calibration] settings, e.g. for an independent fit.");

  m.def(
      "calibrate",
      [](const std::string& config_path, const std::string& mocap, const std::string& joints) {
        const auto cfg = config::load_file(config_path);
        calib::CalibrationResult r;
        {
          py::gil_scoped_release release;
          r = calib::run_calibration(cfg, mocap, joints);
        }
        std::ostringstream toml;
        calib::write_calibration_toml(toml, r, "snakecpp calibrate --mocap " + mocap + " --joints " + joints);
        py::dict d;
        d["n"] = r.n;
        d["estimate"] = params_dict(r.estimate);
        d["initial"] = params_dict(r.initial);
        d["link_length_sigma"] = r.link_length_sigma;
        d["yaw_offsets_sigma"] = py::array_t<double>(r.yaw_offsets_sigma.size(), r.yaw_offsets_sigma.data());
        d["head_body_sigma"] = Eigen::Vector3d(r.head_body_sigma);
        d["tail_body_sigma"] = Eigen::Vector3d(r.tail_body_sigma);
        d["names"] = r.names;
        d["covariance"] = r.covariance;
        d["reduced_chi2"] = r.reduced_chi2;
        d["sigma_scale"] = r.sigma_scale;
        d["rms_position_initial"] = r.rms_position_initial;
        d["rms_yaw_initial"] = r.rms_yaw_initial;
        d["rms_position"] = r.rms_position;
        d["rms_yaw"] = r.rms_yaw;
        d["frames_used"] = r.frames_used;
        d["frames_dropped"] = r.frames_dropped;
        d["mocap_frames"] = r.alignment.mocap_frames;
        d["mocap_occluded"] = r.alignment.mocap_occluded;
        d["t"] = py::array_t<double>(r.t.size(), r.t.data());
        d["residual_initial"] = r.residual_initial;
        d["residual_final"] = r.residual_final;
        d["held"] = r.held;
        d["head_gauge"] = r.head_gauge;
        d["tail_gauge"] = r.tail_gauge;
        d["iterations"] = r.iterations;
        d["solve_seconds"] = r.solve_seconds;
        d["solver_report"] = r.solver_report;
        d["warnings"] = r.warnings;
        d["toml"] = toml.str();
        return d;
      },
      py::arg("config"), py::arg("mocap"), py::arg("joints"),
      "Runs the Ceres calibration (config TOML path, Motive CSV, joint log) and returns the estimate, sigmas, "
      "covariance, residuals before/after and the [calibration] TOML text.");
}

}  // namespace snakecpp::python
