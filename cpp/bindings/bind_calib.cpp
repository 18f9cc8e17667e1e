// Bindings of calib/: the Motive and joint log readers, the aligned samples and the Ceres calibration.
// Errors in the inputs raise ValueError naming the file, line and problem; a fit that cannot run raises
// ValueError too (CalibrationError derives from std::invalid_argument).
//
// The functions return bound classes, the C++ structs themselves where they exist (MotiveTake, PlanarTrack,
// JointLog, Parameters as CalibrationParameters, CalibrationConfig as CalibrationSection), and two binding-side
// structs that add what the Python side needs: CalibrationSamples (the Alignment with the robot's n, the
// [calibration] settings and the held parameters) and CalibrationResult (the C++ result with its TOML text).
// The attribute names are the keys of the dicts these functions used to return. Vectors are read-only NumPy
// arrays; those of std::vector<double> members are views into the object, which they keep alive.
#include <iomanip>
#include <optional>
#include <sstream>
#include <tuple>

#include "common.hpp"
#include "snakecpp/calib/calibration.hpp"
#include "snakecpp/calib/cli.hpp"

namespace snakecpp::python {

namespace {

/// The samples of a take as the fit sees them, with what the Python side needs to redo the fit.
struct CalibrationSamples : calib::Alignment {
  int n = 0;                          ///< number of yaw joints
  calib::CalibrationConfig config;    ///< [calibration] as parsed
  std::vector<std::string> held;      ///< the held parameters, gauge included
};

/// A calibration's result and the [calibration] TOML text that `snakecpp calibrate` writes.
struct CalibrationResult : calib::CalibrationResult {
  std::string toml;  ///< write_calibration_toml's output
};

void make_readonly(py::array& a) { a.attr("setflags")(py::arg("write") = false); }

/// A read-only 1-D view of `v`, kept alive by `owner` (the bound object that holds `v`).
py::array view(const std::vector<double>& v, py::handle owner) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size())}, {}, v.data(), owner);
  make_readonly(a);
  return a;
}

/// A read-only copy: for data that are not contiguous in the C++ object (e.g. a field of every sample).
template <typename T>
py::array readonly(py::array_t<T> a) {
  py::array b = std::move(a);
  make_readonly(b);
  return b;
}

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

template <typename V>
std::string list(const V& v, int size) {
  std::string s = "[";
  for (int i = 0; i < size; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + quoted(v[i]);
  return s + "]";
}

/// One field of every sample as an array of shape (N, dims...).
template <typename F>
py::array per_sample(const std::vector<calib::Sample>& s, std::vector<py::ssize_t> dims, F field) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(s.size())};
  shape.insert(shape.end(), dims.begin(), dims.end());
  py::array_t<double> a(shape);
  double* out = a.mutable_data();
  py::ssize_t per = 1;
  for (auto d : dims) per *= d;
  for (size_t k = 0; k < s.size(); ++k) field(s[k], out + k * per);
  return readonly(std::move(a));
}

void bind_classes(py::module_& m) {
  using calib::PlanarTrack;
  py::class_<PlanarTrack>(m, "PlanarTrack",
                          "The floor track of one rigid body of a Motive take, one entry per exported frame, in metres "
                          "and radians whatever the export's Length Units.")
      .def_readonly("name", &PlanarTrack::name, "rigid body name as in the take")
      .def_property_readonly("x", [](py::object self) { return view(self.cast<const PlanarTrack&>().x, self); },
                             "floor x of every frame [m]")
      .def_property_readonly("y", [](py::object self) { return view(self.cast<const PlanarTrack&>().y, self); },
                             "floor y of every frame [m]")
      .def_property_readonly("yaw", [](py::object self) { return view(self.cast<const PlanarTrack&>().yaw, self); },
                             "heading of the body's +x axis on the floor [rad], in (-pi, pi]")
      .def_property_readonly(
          "valid",
          [](const PlanarTrack& t) {
            py::array_t<bool> v(static_cast<py::ssize_t>(t.valid.size()));
            for (size_t k = 0; k < t.valid.size(); ++k) v.mutable_at(k) = t.valid[k] != 0;
            return readonly(std::move(v));
          },
          "bool per frame: True where the body was tracked, False where occluded (blank cells); x, y, yaw are "
          "NaN there")
      .def_property_readonly("tracked", &PlanarTrack::tracked, "number of frames in which the body was tracked")
      .def("__len__", [](const PlanarTrack& t) { return t.x.size(); })
      .def("__repr__", [](const PlanarTrack& t) {
        return "PlanarTrack(" + quoted(t.name) + ", " + std::to_string(t.x.size()) + " frames, " +
               std::to_string(t.tracked()) + " tracked)";
      });

  using calib::MotiveTake;
  py::class_<MotiveTake>(m, "MotiveTake",
                         "A Motive CSV export reduced to what the calibration needs: the frame times and the floor "
                         "tracks of the head and tail rigid bodies (positions converted to metres).")
      .def_readonly("meta", &MotiveTake::meta, "the key/value pairs of the export's first row (dict of str)")
      .def_readonly("format_version", &MotiveTake::format_version, "\"Format Version\", e.g. '1.25'")
      .def_readonly("frame_rate", &MotiveTake::frame_rate,
                    "\"Export Frame Rate\" (or \"Capture Frame Rate\") [Hz]; 0 if absent")
      .def_readonly("length_units", &MotiveTake::length_units, "\"Length Units\" as written, e.g. 'Millimeters'")
      .def_readonly("to_metres", &MotiveTake::to_metres,
                    "the factor applied to the export's positions to give metres (0.001 for Millimeters)")
      .def_property_readonly("time", [](py::object self) { return view(self.cast<const MotiveTake&>().time, self); },
                             "\"Time (Seconds)\" of every frame [s]")
      .def_readonly("rigid_bodies", &MotiveTake::rigid_bodies, "every rigid body name in the file (list of str)")
      .def_readonly("head", &MotiveTake::head, "PlanarTrack of the [mocap] head_body")
      .def_readonly("tail", &MotiveTake::tail, "PlanarTrack of the [mocap] tail_body")
      .def("__len__", [](const MotiveTake& t) { return t.time.size(); })
      .def("__repr__", [](const MotiveTake& t) {
        std::string s = "MotiveTake(format " + t.format_version + ", " + std::to_string(t.time.size()) + " frames at " +
                        num(t.frame_rate) + " Hz";
        if (!t.time.empty()) s += ", t = " + num(t.time.front()) + " .. " + num(t.time.back()) + " s";
        return s + ", length units " + t.length_units + ", head " + quoted(t.head.name) + " tracked in " +
               std::to_string(t.head.tracked()) + ", tail " + quoted(t.tail.name) + " tracked in " +
               std::to_string(t.tail.tracked()) + ")";
      });

  using calib::JointLog;
  py::class_<JointLog>(m, "JointLog", "The joint readings of a calibration take over time (rows with a blank "
                                      "or non-finite yaw reading skipped).")
      .def_property_readonly("t", [](py::object self) { return view(self.cast<const JointLog&>().t, self); },
                             "sample times [s], strictly increasing, on the log's own clock (before time_offset)")
      .def_property_readonly(
          "yaw",
          [](const JointLog& log) {
            const py::ssize_t N = static_cast<py::ssize_t>(log.t.size());
            const py::ssize_t n = log.yaw.empty() ? 0 : static_cast<py::ssize_t>(log.yaw.front().size());
            py::array_t<double> a({N, n});
            for (py::ssize_t k = 0; k < N; ++k)
              for (py::ssize_t i = 0; i < n; ++i) a.mutable_at(k, i) = log.yaw[k][i];
            return readonly(std::move(a));
          },
          "yaw readings (N, n) [rad], yaw joint i (0-based, head to tail) in column i; offsets not applied")
      .def_property_readonly(
          "max_abs_pitch", [](py::object self) { return view(self.cast<const JointLog&>().max_abs_pitch, self); },
          "largest |pitch reading| of each sample [rad] (0 without pitch columns)")
      .def_readonly("layout", &JointLog::layout, "'joint' (t, joint_1 .. joint_{2n-1}) or 'phi' (our log.csv)")
      .def_readonly("skipped", &JointLog::skipped, "rows skipped for a blank or non-finite yaw reading")
      .def("__len__", [](const JointLog& log) { return log.t.size(); })
      .def("__repr__", [](const JointLog& log) {
        return "JointLog(" + std::to_string(log.t.size()) + " samples of " +
               std::to_string(log.yaw.empty() ? 0 : log.yaw.front().size()) + " yaw joints, t = " +
               num(log.t.empty() ? 0 : log.t.front()) + " .. " + num(log.t.empty() ? 0 : log.t.back()) +
               " s, layout " + quoted(log.layout) + ", " + std::to_string(log.skipped) + " rows skipped)";
      });

  using calib::Parameters;
  py::class_<Parameters>(m, "CalibrationParameters",
                         "The calibration's unknowns in the units of the config: l, the n yaw offsets and the two "
                         "rigid bodies' planar poses on the robot.")
      .def_readonly("link_length", &Parameters::link_length, "l, the length of each of the 2n links [m]")
      .def_property_readonly(
          "yaw_offsets", [](py::object self) { return view(self.cast<const Parameters&>().yaw_offsets, self); },
          "n zero offsets [rad]: true angle = reading + offset")
      .def_readonly("head_body", &Parameters::head_body,
                    "(dx, dy, dyaw) of the head rigid body in the head link frame (origin at the tip) [m, m, rad]")
      .def_readonly("tail_body", &Parameters::tail_body,
                    "(dx, dy, dyaw) of the tail rigid body in the tail wheel frame (origin at the axle) [m, m, rad]")
      .def("__repr__", [](const Parameters& p) {
        return "CalibrationParameters(link_length=" + num(p.link_length) + " m, yaw_offsets=" +
               list(p.yaw_offsets, static_cast<int>(p.yaw_offsets.size())) + " rad, head_body=" +
               list(p.head_body, 3) + ", tail_body=" + list(p.tail_body, 3) + " [m, m, rad])";
      });

  using calib::CalibrationConfig;
  py::class_<CalibrationConfig>(m, "CalibrationSection",
                                "[calibration] as parsed, defaults filled in (docs/calibration.md has every key).")
      .def_readonly("link_length", &CalibrationConfig::link_length, "initial guess of l [m]")
      .def_property_readonly(
          "yaw_offsets", [](py::object self) { return view(self.cast<const CalibrationConfig&>().yaw_offsets, self); },
          "initial yaw offsets, n values [rad]")
      .def_property_readonly(
          "head_body", [](py::object self) { return view(self.cast<const CalibrationConfig&>().head_body, self); },
          "initial (dx, dy, dyaw) of the head rigid body in the head link frame [m, m, rad]")
      .def_property_readonly(
          "tail_body", [](py::object self) { return view(self.cast<const CalibrationConfig&>().tail_body, self); },
          "initial (dx, dy, dyaw) of the tail rigid body in the tail wheel frame [m, m, rad]")
      .def_readonly("head_gauge", &CalibrationConfig::head_gauge, "'head_body_yaw' or 'first_offset'")
      .def_readonly("tail_gauge", &CalibrationConfig::tail_gauge, "'tail_body_yaw' or 'last_offset'")
      .def_readonly("hold", &CalibrationConfig::hold, "further parameters held at their initial values (list of str)")
      .def_property_readonly(
          "link_length_bounds",
          [](py::object self) { return view(self.cast<const CalibrationConfig&>().link_length_bounds, self); },
          "[lo, hi] of the fitted l [m]")
      .def_readonly("yaw_offset_bound", &CalibrationConfig::yaw_offset_bound, "|yaw offset| <= this [rad]")
      .def_readonly("body_position_bound", &CalibrationConfig::body_position_bound,
                    "|dx|, |dy| of both rigid bodies <= this [m]")
      .def_readonly("sigma_position", &CalibrationConfig::sigma_position, "mocap position noise per axis, 1 sigma [m]")
      .def_readonly("sigma_yaw", &CalibrationConfig::sigma_yaw, "mocap yaw noise, 1 sigma [rad]")
      .def_readonly("encoder_resolution", &CalibrationConfig::encoder_resolution, "joint reading step [rad]")
      .def_readonly("loss", &CalibrationConfig::loss, "robust loss: 'huber', 'cauchy' or 'none'")
      .def_readonly("loss_scale", &CalibrationConfig::loss_scale,
                    "loss threshold in units of the whitened residual norm")
      .def_readonly("align", &CalibrationConfig::align, "residuals at joint samples ('joints') or mocap frames ('mocap')")
      .def_readonly("max_joint_gap", &CalibrationConfig::max_joint_gap,
                    "align = 'mocap': largest joint-log gap to interpolate over [s]")
      .def_readonly("time_offset", &CalibrationConfig::time_offset,
                    "added to the joint log's t to put it on the mocap clock [s]")
      .def_readonly("max_pitch", &CalibrationConfig::max_pitch,
                    "samples with any |pitch joint| above this are dropped [rad]")
      .def_readonly("min_frames", &CalibrationConfig::min_frames, "fewest usable samples")
      .def_readonly("max_iterations", &CalibrationConfig::max_iterations, "solver iterations per pass")
      .def_readonly("sigma_scale", &CalibrationConfig::sigma_scale,
                    "'chi2': sigma *= sqrt(max(1, reduced chi^2)); 'none'")
      .def_readonly("max_reduced_chi2", &CalibrationConfig::max_reduced_chi2,
                    "a fit with a larger reduced chi^2 is rejected (nothing written without --force, exit 3)")
      .def("__repr__", [](const CalibrationConfig& c) {
        return "CalibrationSection(link_length=" + num(c.link_length) + " m, head_gauge=" + quoted(c.head_gauge) +
               ", tail_gauge=" + quoted(c.tail_gauge) + ", hold=" + strings(c.hold) + ", loss=" + quoted(c.loss) +
               ", align=" + quoted(c.align) + ", sigma_position=" + num(c.sigma_position) + " m, sigma_yaw=" +
               num(c.sigma_yaw) + " rad)";
      });

  py::class_<CalibrationSamples>(
      m, "CalibrationSamples",
      "The aligned samples of a take (joint readings and the measured pose of the tail body in the head body's "
      "frame at the same instants, their variance scales and whitening at the initial guess), what the alignment "
      "dropped, and the [calibration] settings: everything an independent fit needs.")
      .def_readonly("n", &CalibrationSamples::n, "number of yaw joints")
      .def_property_readonly(
          "t",
          [](const CalibrationSamples& a) {
            return per_sample(a.samples, {}, [](const calib::Sample& s, double* o) { o[0] = s.t; });
          },
          "sample times on the mocap clock [s], shape (N,)")
      .def_property_readonly(
          "reading",
          [](const CalibrationSamples& a) {
            const int n = a.n;
            return per_sample(a.samples, {n}, [n](const calib::Sample& s, double* o) {
              for (int i = 0; i < n; ++i) o[i] = s.reading(i);
            });
          },
          "yaw readings (N, n) [rad], offsets not applied")
      .def_property_readonly(
          "measured",
          [](const CalibrationSamples& a) {
            return per_sample(a.samples, {3}, [](const calib::Sample& s, double* o) {
              for (int r = 0; r < 3; ++r) o[r] = s.measured(r);
            });
          },
          "tail body pose in the head body's frame (N, 3): x, y [m], yaw [rad]")
      .def_property_readonly(
          "mocap_variance_scale",
          [](const CalibrationSamples& a) {
            return per_sample(a.samples, {}, [](const calib::Sample& s, double* o) { o[0] = s.mocap_variance_scale; });
          },
          "factor on the mocap variances (N,): (1 - a)^2 + a^2 where the mocap was interpolated with weight a")
      .def_property_readonly(
          "joint_variance_scale",
          [](const CalibrationSamples& a) {
            return per_sample(a.samples, {}, [](const calib::Sample& s, double* o) { o[0] = s.joint_variance_scale; });
          },
          "factor on the encoder variances (N,): (1 - a)^2 + a^2 where the readings were interpolated")
      .def_property_readonly(
          "sqrt_information",
          [](const CalibrationSamples& a) {
            return per_sample(a.samples, {3, 3}, [](const calib::Sample& s, double* o) {
              for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) o[3 * r + c] = s.sqrt_information(r, c);
            });
          },
          "whitening W (N, 3, 3) at the initial guess, W^T W = Sigma^-1 (1/m for x, y, 1/rad for yaw)")
      .def_readonly("config", &CalibrationSamples::config, "CalibrationSection: [calibration] as parsed")
      .def_readonly("held", &CalibrationSamples::held, "the held parameters, gauge included (list of str)")
      .def_readonly("candidates", &CalibrationSamples::candidates,
                    "joint samples (align = 'joints') or mocap frames ('mocap') considered")
      .def_readonly("outside", &CalibrationSamples::outside, "candidates outside the time overlap of take and log")
      .def_readonly("dropped_occluded", &CalibrationSamples::dropped_occluded,
                    "candidates without tracked bracketing frames / joint samples")
      .def_readonly("dropped_pitch", &CalibrationSamples::dropped_pitch, "candidates with |pitch| > max_pitch")
      .def_readonly("mocap_frames", &CalibrationSamples::mocap_frames, "frames in the take")
      .def_readonly("mocap_occluded", &CalibrationSamples::mocap_occluded,
                    "frames in which the head or the tail body was occluded")
      .def_readonly("overlap_begin", &CalibrationSamples::overlap_begin, "start of the time overlap [s]")
      .def_readonly("overlap_end", &CalibrationSamples::overlap_end, "end of the time overlap [s]")
      .def("__len__", [](const CalibrationSamples& a) { return a.samples.size(); })
      .def("__repr__", [](const CalibrationSamples& a) {
        return "CalibrationSamples(n=" + std::to_string(a.n) + ", " + std::to_string(a.samples.size()) +
               " samples of " + std::to_string(a.candidates) + " candidates (align " + quoted(a.config.align) + "), " +
               std::to_string(a.outside) + " outside the overlap, " + std::to_string(a.dropped_occluded) +
               " occluded, " + std::to_string(a.dropped_pitch) + " over max_pitch, held " + strings(a.held) + ")";
      });

  using R = calib::CalibrationResult;
  py::class_<CalibrationResult>(
      m, "CalibrationResult",
      "What a calibration found: the estimate and the initial guess, 1-sigma and covariance, residuals before and "
      "after the fit (tail body in the head body's frame), frame counts, solver statistics, and the [calibration] "
      "TOML text that `snakecpp calibrate` writes.")
      .def_readonly("n", &R::n, "number of yaw joints")
      .def_readonly("estimate", &R::estimate, "CalibrationParameters: the fit")
      .def_readonly("initial", &R::initial, "CalibrationParameters: the initial guess ([calibration])")
      .def_readonly("link_length_sigma", &R::link_length_sigma, "1-sigma of l [m] (0 if held)")
      .def_property_readonly(
          "yaw_offsets_sigma",
          [](py::object self) { return view(self.cast<const CalibrationResult&>().yaw_offsets_sigma, self); },
          "1-sigma of each yaw offset (n,) [rad] (0 where held)")
      .def_readonly("head_body_sigma", &R::head_body_sigma, "1-sigma of head_body (3,) [m, m, rad] (0 where held)")
      .def_readonly("tail_body_sigma", &R::tail_body_sigma, "1-sigma of tail_body (3,) [m, m, rad] (0 where held)")
      .def_readonly("names", &R::names, "the n + 7 parameter names in the order of `covariance` (list of str)")
      .def_readonly("covariance", &R::covariance,
                    "covariance (n + 7, n + 7) in `names` order, after sigma scaling [SI units squared]; rows and "
                    "columns of held parameters are 0")
      .def_readonly("reduced_chi2", &R::reduced_chi2, "2 cost / (residuals - free parameters), without the loss")
      .def_readonly("sigma_scale", &R::sigma_scale, "factor applied to every sigma (sqrt of the covariance's)")
      .def_readonly("rms_position_initial", &R::rms_position_initial,
                    "RMS of the relative position error at the initial guess [m]")
      .def_readonly("rms_yaw_initial", &R::rms_yaw_initial, "RMS of the relative yaw error at the initial guess [rad]")
      .def_readonly("rms_position", &R::rms_position, "RMS of the relative position error at the fit [m]")
      .def_readonly("rms_yaw", &R::rms_yaw, "RMS of the relative yaw error at the fit [rad]")
      .def_readonly("frames_used", &R::frames_used, "samples in the fit")
      .def_readonly("frames_dropped", &R::frames_dropped,
                    "candidates not used (outside the overlap, occluded, over max_pitch)")
      .def_property_readonly(
          "mocap_frames", [](const CalibrationResult& r) { return r.alignment.mocap_frames; }, "frames in the take")
      .def_property_readonly(
          "mocap_occluded", [](const CalibrationResult& r) { return r.alignment.mocap_occluded; },
          "frames in which the head or the tail body was occluded")
      .def_property_readonly("t", [](py::object self) { return view(self.cast<const CalibrationResult&>().t, self); },
                             "sample times (frames_used,) [s]")
      .def_readonly("residual_initial", &R::residual_initial,
                    "predicted - measured relative pose (frames_used, 3) at the initial guess: x, y [m], yaw [rad]")
      .def_readonly("residual_final", &R::residual_final,
                    "predicted - measured relative pose (frames_used, 3) at the fit: x, y [m], yaw [rad]")
      .def_readonly("held", &R::held, "the held parameters, gauge included (list of str)")
      .def_readonly("head_gauge", &R::head_gauge, "[calibration] head_gauge used")
      .def_readonly("tail_gauge", &R::tail_gauge, "[calibration] tail_gauge used")
      .def_readonly("iterations", &R::iterations, "solver iterations (both passes)")
      .def_readonly("solve_seconds", &R::solve_seconds, "wall time of the solves and the covariance [s]")
      .def_readonly("solver_report", &R::solver_report, "Ceres' brief report of the last pass")
      .def_readonly("warnings", &R::warnings, "e.g. a parameter stopped at its bound (list of str)")
      .def_readonly("rejected", &R::rejected,
                    "reduced_chi2 > max_reduced_chi2: the residuals reject the fit (the CLIs write nothing without "
                    "--force and exit 3)")
      .def_readonly("max_reduced_chi2", &R::max_reduced_chi2, "the threshold the fit was judged by")
      .def_readonly("rejection", &R::rejection, "why the fit was rejected and what probably went wrong ('' if not)")
      .def_property_readonly(
          "input_drops",
          [](const CalibrationResult& r) {
            py::dict d;
            d["mocap_nonfinite_rows"] = r.input.mocap_nonfinite_rows;
            d["mocap_short_rows"] = r.input.mocap_short_rows;
            d["joint_skipped_rows"] = r.input.joint_skipped_rows;
            d["joint_short_rows"] = r.input.joint_short_rows;
            d["total"] = r.input.total();
            return d;
          },
          "input rows dropped before the alignment (dict of int): mocap_nonfinite_rows (inf / nan in a body's "
          "cells), mocap_short_rows, joint_skipped_rows (blank / non-finite / missing yaw), joint_short_rows, total")
      .def_readonly("toml", &CalibrationResult::toml,
                    "the result as a [calibration] TOML table, the text of `snakecpp calibrate --out`")
      .def("__repr__", [](const CalibrationResult& r) {
        return "CalibrationResult(n=" + std::to_string(r.n) + ", link_length=" + num(r.estimate.link_length) +
               " +- " + num(r.link_length_sigma) + " m, frames_used=" + std::to_string(r.frames_used) +
               ", frames_dropped=" + std::to_string(r.frames_dropped) + ", reduced_chi2=" + num(r.reduced_chi2) +
               ", rms_position=" + num(r.rms_position) + " m (initial " + num(r.rms_position_initial) +
               "), rms_yaw=" + num(r.rms_yaw) + " rad (initial " + num(r.rms_yaw_initial) + "), iterations=" +
               std::to_string(r.iterations) + ", " + std::to_string(r.warnings.size()) + " warnings)";
      });
}

}  // namespace

void bind_calib(py::module_& parent) {
  py::module_ m = parent.def_submodule("calib", "Calibration: Motive / joint log readers and the Ceres fit.");
  bind_classes(m);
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
        return calib::read_motive_csv(path, mc);
      },
      py::arg("path"), py::arg("up_axis") = "y", py::arg("head_body") = "head", py::arg("tail_body") = "tail",
      "Reads a Motive CSV export into a MotiveTake: frame times and the head and tail rigid bodies' floor tracks "
      "(PlanarTrack: x, y [m], yaw [rad], valid) in metres whatever the export's Length Units.");

  m.def(
      "read_joint_log",
      [](const std::string& path, int n) {
        if (n < 4 || n > kMaxWheels)
          throw std::invalid_argument("n = " + std::to_string(n) + " is out of range: need 4 <= n <= " +
                                      std::to_string(kMaxWheels));
        return calib::read_joint_log(path, n);
      },
      py::arg("path"), py::arg("n"),
      "Reads a joint log (t, joint_1..joint_{2n-1} or phi_0..phi_{n-1}) into a JointLog: t [s], yaw (N, n) [rad].");

  m.def(
      "calibration_samples",
      [](const std::string& config_path, const std::string& mocap, const std::string& joints) {
        const auto cfg = config::load_file(config_path);
        const auto& mc = cfg.mocap;
        const auto& cal = cfg.calibration;
        const int n = cfg.robot.n;
        CalibrationSamples s;
        static_cast<calib::Alignment&>(s) =
            calib::align_samples(calib::read_motive_csv(mocap, mc), calib::read_joint_log(joints, n), cal, n);
        calib::Parameters p;
        p.link_length = cal.link_length;
        p.yaw_offsets = cal.yaw_offsets;
        p.head_body << cal.head_body[0], cal.head_body[1], cal.head_body[2];
        p.tail_body << cal.tail_body[0], cal.tail_body[1], cal.tail_body[2];
        calib::update_whitening(s.samples, p, cal);
        s.n = n;
        s.config = cal;
        s.held = calib::held_parameters(cal, n);
        return s;
      },
      py::arg("config"), py::arg("mocap"), py::arg("joints"),
      "The CalibrationSamples of a take (config TOML path, Motive CSV, joint log): readings, measured relative "
      "pose, variance scales, whitening at the initial guess, the alignment's counts and the [calibration] "
      "settings, e.g. for an independent fit.");

  m.def(
      "calibrate",
      [](const std::string& config_path, const std::string& mocap, const std::string& joints) {
        const auto cfg = config::load_file(config_path);
        CalibrationResult r;
        {
          py::gil_scoped_release release;
          static_cast<calib::CalibrationResult&>(r) = calib::run_calibration(cfg, mocap, joints);
        }
        std::ostringstream toml;
        calib::write_calibration_toml(toml, r, "snakecpp calibrate --mocap " + mocap + " --joints " + joints);
        r.toml = toml.str();
        return r;
      },
      py::arg("config"), py::arg("mocap"), py::arg("joints"),
      "Runs the Ceres calibration (config TOML path, Motive CSV, joint log) and returns a CalibrationResult: the "
      "estimate, sigmas, covariance, residuals before/after and the [calibration] TOML text.");

  // The command line of snake-calibrate (calib/cli.hpp), for `snakecpp calibrate`: its flags and its run, so that
  // the Python command neither repeats the flags nor the rules of what is written and which status is returned.
  m.def(
      "cli_flags",
      [] {
        // (name, metavar, required, help) with a typed signature, so that the stubs (and mypy on calibrate.py)
        // know the shape.
        std::vector<std::tuple<std::string, std::optional<std::string>, bool, std::string>> out;
        for (const auto& f : calib::cli_flags())
          out.emplace_back(f.name, f.metavar ? std::optional<std::string>(f.metavar) : std::nullopt, f.required,
                           f.help);
        return out;
      },
      "The flags of snake-calibrate and snakecpp calibrate (calib/cli.hpp): a list of (name, metavar or None for a "
      "switch, required, help), in the order of the usage line.");
  m.def(
      "run_cli",
      [](const std::string& config, const std::string& mocap, const std::string& joints, const std::string& out,
         const std::string& residuals, bool quiet, bool force, const std::string& program) {
        calib::CliOptions o{config, mocap, joints, out, residuals, quiet, force};
        std::ostringstream so, se;
        CalibrationResult r;
        int status = 0;
        {
          py::gil_scoped_release release;
          status = calib::run_cli(o, program, so, se, &r);
        }
        std::optional<CalibrationResult> result;
        if (r.n > 0) {  // the fit ran (also when its residuals reject it): the caller can draw it
          std::ostringstream toml;
          calib::write_calibration_toml(toml, r, program + " --mocap " + mocap + " --joints " + joints);
          r.toml = toml.str();
          result = std::move(r);
        }
        return std::make_tuple(status, so.str(), se.str(), std::move(result));
      },
      py::arg("config"), py::arg("mocap"), py::arg("joints"), py::arg("out"), py::arg("residuals") = "",
      py::arg("quiet") = false, py::arg("force") = false, py::arg("program") = "snakecpp calibrate",
      "snake-calibrate's run (calib/cli.hpp) with its flags as arguments (residuals '' = not written): the fit, "
      "--out (not written when the residuals reject the fit, unless force), --residuals, and the report. Returns "
      "(exit status, stdout text, stderr text, CalibrationResult or None when the fit did not run); the status "
      "is 0 ok, 2 bad input, 3 the residuals reject the fit, 1 anything else.");
}

}  // namespace snakecpp::python
