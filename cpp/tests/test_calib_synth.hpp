#pragma once
// Synthetic calibration recordings for the C++ tests: a slow serpenoid with a moving head, produced by the core's
// forward kinematics with known parameters, written as a Motive CSV export (with a second rigid body, rigid body
// markers and mean marker error columns, as Motive writes them) and a joint log.
//
// Noise, as the calibration issue asks: 1 mm per axis and 0.1 deg per axis on the mocap, joint readings
// quantised to 2 pi / 4096 (0.088 deg, the XH430's resolution), 2 % of mocap frames with one body occluded,
// mocap at 120 Hz and joints at 50 Hz on the same clock with a phase offset.
#include <cmath>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "snakecpp/calib/planar_pose.hpp"
#include "snakecpp/planar/model.hpp"

namespace synth {

using snakecpp::Vector3;

struct Truth {
  int n = 9;
  double l = 0.0702;
  std::vector<double> offsets = {0.021, -0.035, 0.012, 0.030, -0.018, 0.006, -0.027, 0.015, -0.009};
  Vector3<double> head_body = Vector3<double>(-0.031, 0.0042, 0.035);
  Vector3<double> tail_body = Vector3<double>(0.012, -0.0061, -0.028);
};

struct Options {
  double duration = 60;
  double mocap_rate = 120;
  double joint_rate = 50;
  double joint_phase = 0.0031;             // joint clock starts this much after the mocap's first frame [s]
  double sigma_position = 1e-3;            // per axis [m]
  double sigma_rotation = 0.1 * M_PI / 180;  // per axis [rad]
  double quantum = 2 * M_PI / 4096;        // encoder step [rad]
  double occluded = 0.02;                  // fraction of frames with one body blank
  std::string up_axis = "y";
  std::string units = "Millimeters";       // or "Meters", "Centimeters"
  std::string version = "1.25";            // 1.25 writes the Parent row
  unsigned seed = 1;
};

/// The true yaw angles at time t: a travelling wave plus a slower one, so that every joint sweeps its range.
inline snakecpp::VectorN<double> true_phi(int n, double t) {
  snakecpp::VectorN<double> phi(n);
  for (int i = 0; i < n; ++i)
    phi(i) = 0.55 * std::sin(2 * M_PI * 0.08 * t - 0.9 * i) + 0.25 * std::sin(2 * M_PI * 0.031 * t + 1.7 * i) +
             0.1 * std::cos(2 * M_PI * 0.013 * t + i);
  return phi;
}

/// The true head tip pose at time t: drifting and turning on the floor.
inline Vector3<double> true_head(double t) {
  return Vector3<double>(0.5 + 0.3 * std::sin(2 * M_PI * 0.011 * t), -0.2 + 0.25 * std::sin(2 * M_PI * 0.017 * t),
                         1.2 + 0.6 * std::sin(2 * M_PI * 0.02 * t));
}

struct Recording {
  std::string take;    // Motive CSV text
  std::string joints;  // joint log text
};

/// Quaternion (x, y, z, w) of a yaw about the up axis, perturbed by a small world-frame rotation vector w.
inline void noisy_quaternion(double yaw, const std::string& up, const double w[3], double q[4]) {
  double b[4] = {0, 0, 0, std::cos(yaw / 2)};
  if (up == "y") b[1] = std::sin(yaw / 2);
  else b[2] = std::sin(yaw / 2);
  // dq = (w / 2, 1) normalised; q = dq * b.
  double d[4] = {w[0] / 2, w[1] / 2, w[2] / 2, 1};
  const double dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 1);
  for (double& v : d) v /= dn;
  q[3] = d[3] * b[3] - d[0] * b[0] - d[1] * b[1] - d[2] * b[2];
  q[0] = d[3] * b[0] + d[0] * b[3] + d[1] * b[2] - d[2] * b[1];
  q[1] = d[3] * b[1] - d[0] * b[2] + d[1] * b[3] + d[2] * b[0];
  q[2] = d[3] * b[2] + d[0] * b[1] - d[1] * b[0] + d[2] * b[3];
}

inline Recording make(const Truth& truth, const Options& o) {
  using snakecpp::calib::compose;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const snakecpp::PlanarModeld model(truth.n, truth.l);
  const double scale = o.units == "Millimeters" ? 1000 : o.units == "Centimeters" ? 100 : 1;
  std::ostringstream m;
  m.precision(9);
  const int frames = static_cast<int>(o.duration * o.mocap_rate);
  m << "Format Version," << o.version << ",Take Name,synthetic,Take Notes,,Capture Frame Rate," << o.mocap_rate
    << ",Export Frame Rate," << o.mocap_rate << ",Capture Start Time,2026-12-13 09.00.00.000 AM,Total Frames in Take,"
    << frames << ",Total Exported Frames," << frames << ",Rotation Type,Quaternion,Length Units," << o.units
    << ",Coordinate Space,Global\n\n";
  // Columns: head (8), a head marker (4), tail (8), an unrelated rigid body "cart" (8).
  struct Col { std::string type, name, id, comp, axis; };
  std::vector<Col> cols;
  auto body = [&](const std::string& name, const std::string& id) {
    for (const char* a : {"X", "Y", "Z", "W"}) cols.push_back({"Rigid Body", name, id, "Rotation", a});
    for (const char* a : {"X", "Y", "Z"}) cols.push_back({"Rigid Body", name, id, "Position", a});
    cols.push_back({"Rigid Body", name, id, "Mean Marker Error", ""});
  };
  body("head", "1");
  for (const char* a : {"X", "Y", "Z"}) cols.push_back({"Rigid Body Marker", "head:Marker1", "1", "Position", a});
  cols.push_back({"Rigid Body Marker", "head:Marker1", "1", "Marker Quality", ""});
  body("tail", "2");
  body("cart", "3");
  auto row = [&](const std::string& label, auto field) {
    m << "," << label;
    for (const auto& c : cols) m << "," << field(c);
    m << "\n";
  };
  row("Type", [](const Col& c) { return c.type; });
  row("Name", [](const Col& c) { return c.name; });
  row("ID", [](const Col& c) { return c.id; });
  if (o.version == "1.25") row("Parent", [](const Col&) { return std::string(); });
  row("", [](const Col& c) { return c.comp; });
  m << "Frame,Time (Seconds)";
  for (const auto& c : cols) m << "," << c.axis;
  m << "\n";
  for (int k = 0; k < frames; ++k) {
    const double t = k / o.mocap_rate;
    const Vector3<double> tip = true_head(t);
    const auto phi = true_phi(truth.n, t);
    const Vector3<double> hb = compose(tip, truth.head_body);
    const Vector3<double> tb = compose(compose(tip, model.point_pose(Vector3<double>::Zero(), phi, truth.n - 1)),
                                       truth.tail_body);
    int blank = -1;
    if (uni(rng) < o.occluded) blank = uni(rng) < 0.5 ? 0 : 1;
    m << k << "," << t;
    for (int b = 0; b < 3; ++b) {
      const Vector3<double> p = b == 0 ? hb : b == 1 ? tb : Vector3<double>(1.5, 0.3, 0.2);
      const double w[3] = {o.sigma_rotation * gauss(rng), o.sigma_rotation * gauss(rng), o.sigma_rotation * gauss(rng)};
      double q[4];
      noisy_quaternion(p(2), o.up_axis, w, q);
      const double h = 0.08;
      double pos[3];
      if (o.up_axis == "y") {
        pos[0] = p(0);
        pos[1] = h;
        pos[2] = -p(1);
      } else {
        pos[0] = p(0);
        pos[1] = p(1);
        pos[2] = h;
      }
      for (double& v : pos) v = (v + o.sigma_position * gauss(rng)) * scale;
      if (b == blank) {
        m << ",,,,,,,,";
      } else {
        m << "," << q[0] << "," << q[1] << "," << q[2] << "," << q[3] << "," << pos[0] << "," << pos[1] << ","
          << pos[2] << "," << 0.0002 * scale;
      }
      if (b == 0) m << "," << pos[0] + 0.01 * scale << "," << pos[1] << "," << pos[2] << ",1";
    }
    m << "\n";
  }
  std::ostringstream j;
  j.precision(12);
  j << "t";
  for (int i = 1; i <= 2 * truth.n - 1; ++i) j << ",joint_" << i;
  j << "\n";
  const int samples = static_cast<int>((o.duration - o.joint_phase) * o.joint_rate);
  auto quant = [&](double x) { return o.quantum > 0 ? std::round(x / o.quantum) * o.quantum : x; };
  for (int s = 0; s < samples; ++s) {
    const double t = o.joint_phase + s / o.joint_rate;
    const auto phi = true_phi(truth.n, t);
    j << t;
    for (int i = 0; i < truth.n; ++i) {
      j << "," << quant(phi(i) - truth.offsets[i]);          // reading = true - offset
      if (i + 1 < truth.n) j << "," << quant(0.0);            // pitch
    }
    j << "\n";
  }
  return {m.str(), j.str()};
}

}  // namespace synth
