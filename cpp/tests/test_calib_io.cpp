// Calibration inputs: the Motive CSV parser, the joint log parser, the [mocap] / [calibration] config and the
// errors for bad files (each must name the problem).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include "snakecpp/calib/calibration.hpp"
#include "test_calib_synth.hpp"

namespace {

using namespace snakecpp;
using namespace snakecpp::calib;

MotiveTake parse_take(const std::string& text, MocapConfig mc = {}) {
  std::istringstream in(text);
  return parse_motive_csv(in, "take.csv", mc);
}

JointLog parse_log(const std::string& text, int n) {
  std::istringstream in(text);
  return parse_joint_log(in, "joints.csv", n);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kHeader =
    "Format Version,1.25,Take Name,t,Export Frame Rate,120,Rotation Type,Quaternion,Length Units,Millimeters\n"
    "\n"
    ",Type,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,"
    "Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body\n"
    ",Name,head,head,head,head,head,head,head,tail,tail,tail,tail,tail,tail,tail\n"
    ",ID,1,1,1,1,1,1,1,2,2,2,2,2,2,2\n"
    ",Parent,,,,,,,,,,,,,,\n"
    ",,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Rotation,Rotation,Rotation,Rotation,"
    "Position,Position,Position\n"
    "Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,X,Y,Z,W,X,Y,Z\n";

TEST(CalibMotive, ParsesHeaderByContentConvertsUnitsAndAxes) {
  // Yaw 90 deg about +Y: q = (0, sin 45, 0, cos 45). Floor: x = X, y = -Z.
  const double s = std::sqrt(0.5);
  std::ostringstream t;
  t << kHeader << "0,0.0,0," << s << ",0," << s << ",100,80,-200,0,0,0,1,1000,80,0\n"
    << "1,0.00833,,,,,,,,0,0,0,1,1000,80,0\n";
  const auto take = parse_take(t.str());
  EXPECT_EQ(take.format_version, "1.25");
  EXPECT_DOUBLE_EQ(take.frame_rate, 120);
  EXPECT_DOUBLE_EQ(take.to_metres, 0.001);
  ASSERT_EQ(take.time.size(), 2u);
  EXPECT_NEAR(take.head.x[0], 0.1, 1e-12);
  EXPECT_NEAR(take.head.y[0], 0.2, 1e-12);
  EXPECT_NEAR(take.head.yaw[0], M_PI / 2, 1e-12);
  EXPECT_NEAR(take.tail.x[0], 1.0, 1e-12);
  EXPECT_TRUE(take.head.valid[0]);
  EXPECT_FALSE(take.head.valid[1]);  // blank cells: occluded
  EXPECT_TRUE(take.tail.valid[1]);
  // Z-up: floor (X, Y), yaw about +Z: q = (0, 0, sin 45, cos 45).
  MocapConfig z;
  z.up_axis = "z";
  std::ostringstream tz;
  tz << kHeader << "0,0.0,0,0," << s << "," << s << ",100,80,-200,0,0,0,1,1000,80,0\n";
  const auto takez = parse_take(tz.str(), z);
  EXPECT_NEAR(takez.head.y[0], 0.08, 1e-12);
  EXPECT_NEAR(takez.head.yaw[0], M_PI / 2, 1e-12);
}

TEST(CalibMotive, SyntheticExportsOfBothFormatsParse) {
  synth::Truth truth;
  for (const char* version : {"1.23", "1.25"}) {
    synth::Options o;
    o.duration = 2;
    o.version = version;
    const auto rec = synth::make(truth, o);
    const auto take = parse_take(rec.take);
    EXPECT_EQ(take.time.size(), 240u);
    EXPECT_EQ(take.rigid_bodies.size(), 3u);  // head, tail, cart
    // Frame 0 head body = true head tip composed with the head body pose (noise 1 mm, 0.1 deg).
    const Vector3<double> hb = compose(synth::true_head(0), truth.head_body);
    if (take.head.valid[0]) {
      EXPECT_NEAR(take.head.x[0], hb(0), 0.005);
      EXPECT_NEAR(take.head.y[0], hb(1), 0.005);
      EXPECT_NEAR(take.head.yaw[0], hb(2), 0.01);
    }
  }
}

TEST(CalibMotive, BadFilesNameTheProblem) {
  const std::string h = kHeader;
  const std::string row = "0,0.0,0,0,0,1,100,80,-200,0,0,0,1,1000,80,0\n";
  auto replace = [](std::string s, const std::string& a, const std::string& b) {
    return s.replace(s.find(a), a.size(), b);
  };
  EXPECT_NE(error_of([&] { parse_take("Frame,Time\n"); }).find("not a Motive CSV export"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_take(replace(h, "Millimeters", "Inches") + row); }).find("Length Units = \"Inches\""),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_take(replace(h, "Quaternion", "XYZ") + row); }).find("Rotation Type is \"XYZ\""),
            std::string::npos);
  // Wrong units: a take in millimetres declared as metres puts the robot kilometres away.
  EXPECT_NE(error_of([&] { parse_take(replace(h, "Millimeters", "Meters") + "0,0.0,0,0,0,1,100,80,-2000,0,0,0,1,1000,"
                                                                           "80,0\n"); })
                .find("wrong units"),
            std::string::npos);
  MocapConfig mc;
  mc.tail_body = "tail_rb";
  const std::string e = error_of([&] { parse_take(h + row, mc); });
  EXPECT_NE(e.find("unknown rigid body \"tail_rb\""), std::string::npos) << e;
  EXPECT_NE(e.find("\"head\", \"tail\""), std::string::npos) << e;
  // Missing column: drop the tail's Position Z.
  std::string missing = replace(h, ",Position,Position,Position\nFrame", ",Position,Position,Other\nFrame");
  EXPECT_NE(error_of([&] { parse_take(missing + row); }).find("\"tail\" has no Position Z column"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_take(h); }).find("no frames"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_take(h + "0,0.0,,,,,,,,0,0,0,1,1000,80,0\n1,0.1,,,,,,,,0,0,0,1,1000,80,0\n"); })
                .find("\"head\" is occluded in every one of the 2 frames"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_take(h + "0,0.0,0,0,0,1,abc,80,-200,0,0,0,1,1000,80,0\n"); })
                .find("take.csv:9: column 7 (Position X) is not a number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_take("Format Version,1.25,Rotation Type,Quaternion,Length Units,Meters\n,Name,a\n"); })
                .find("no column header row"),
            std::string::npos);
}

TEST(CalibJointLog, ReadsBothLayoutsAndRejectsBadLogs) {
  const auto a = parse_log("t,joint_1,joint_2,joint_3,joint_4,joint_5,joint_6,joint_7\n0,0.1,0.01,0.2,0,0.3,-0.02,0.4\n"
                           "0.02,0.11,0,0.21,0,0.31,0,0.41\n",
                           4);
  EXPECT_EQ(a.layout, "joint");
  ASSERT_EQ(a.t.size(), 2u);
  EXPECT_DOUBLE_EQ(a.yaw[0][1], 0.2);  // joint_3 is yaw joint 1
  EXPECT_DOUBLE_EQ(a.yaw[0][3], 0.4);
  EXPECT_DOUBLE_EQ(a.max_abs_pitch[0], 0.02);
  const auto b = parse_log("t,x_h,phi_0,phi_1,phi_2,phi_3,u_0\n0,1,0.1,0.2,0.3,0.4,9\n0.05,1,0.1,,0.3,0.4,9\n", 4);
  EXPECT_EQ(b.layout, "phi");
  EXPECT_EQ(b.t.size(), 1u);
  EXPECT_EQ(b.skipped, 1);
  EXPECT_NE(error_of([&] { parse_log("time,joint_1\n0,0\n", 4); }).find("missing column \"t\""), std::string::npos);
  EXPECT_NE(error_of([&] { parse_log("t,joint_1,joint_3,joint_5\n0,0,0,0\n", 4); }).find("missing column joint_7"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_log("t,joint_1,joint_3,joint_5,joint_7\n0,0,45,0,0\n", 4); }).find("radians"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_log("t,joint_1,joint_3,joint_5,joint_7,joint_8\n0,0,0,0,0,0\n", 4); })
                .find("wrong n"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_log("t,phi_0,phi_1,phi_2,phi_3\n1,0,0,0,0\n0.5,0,0,0,0\n", 4); })
                .find("does not increase"),
            std::string::npos);
}

TEST(CalibAlign, NoOverlapAndTooFewFramesAreClearErrors) {
  synth::Truth truth;
  synth::Options o;
  o.duration = 3;
  const auto rec = synth::make(truth, o);
  const auto take = parse_take(rec.take);
  // Shift the joint log by 100 s.
  std::istringstream jin(rec.joints);
  auto log = parse_joint_log(jin, "j", truth.n);
  for (double& t : log.t) t += 100;
  CalibrationConfig cal;
  cal.yaw_offsets.assign(truth.n, 0);
  const std::string e = error_of([&] { align_samples(take, log, cal, truth.n); });
  EXPECT_NE(e.find("does not overlap the mocap take"), std::string::npos) << e;
  // A known clock offset puts the log back on the mocap clock.
  cal.time_offset = -100;
  EXPECT_EQ(align_samples(take, log, cal, truth.n).outside, 0);
  cal.time_offset = 0;
  // 3 s at 50 Hz = 150 samples; ask for 1000.
  for (double& t : log.t) t -= 100;
  cal.min_frames = 1000;
  const std::string f = error_of([&] { calibrate(align_samples(take, log, cal, truth.n), truth.n, cal); });
  EXPECT_NE(f.find("too few usable frames"), std::string::npos) << f;
  EXPECT_NE(f.find("min_frames = 1000"), std::string::npos) << f;
}

TEST(CalibConfig, ParsesSectionsRejectsUnknownKeysAndReadsItsOwnOutput) {
  const std::string base = "[robot]\nn = 8\n[modes]\nn_g = 3\nn_l = 3\n[initial]\nphi = [0.1, 0.2, 0.3, 0.4, 0, 0, 0, 0]\n";
  auto cfg = config::parse(base + "[mocap]\nup_axis = \"z\"\nhead_body = \"H\"\n[calibration]\nhold = "
                                  "[\"link_length\", \"yaw_offsets[2]\"]\nhead_gauge = \"first_offset\"\n");
  const auto& mc = cfg.mocap;
  EXPECT_EQ(mc.up_axis, "z");
  EXPECT_EQ(mc.head_body, "H");
  EXPECT_EQ(mc.tail_body, "tail");
  const auto& cal = cfg.calibration;
  EXPECT_EQ(cal.hold.size(), 2u);
  EXPECT_EQ(cal.yaw_offsets.size(), 8u);
  const auto held = held_parameters(cal, 8);
  EXPECT_EQ(held, (std::vector<std::string>{"link_length", "yaw_offsets[0]", "yaw_offsets[2]", "tail_body[2]"}));
  EXPECT_NE(error_of([&] { (void)config::parse(base + "[mocap]\nup = \"y\"\n"); })
                .find("unknown key [mocap] up"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)config::parse(base + "[mocap]\nup_axis = \"x\"\n"); })
                .find("[mocap] up_axis = \"x\" is not allowed"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)config::parse(base + "[calibration]\nhold = [\"l\"]\n"); })
                .find("hold[0] must be one of"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)config::parse(base + "[calibration]\nlos = \"huber\"\n"); })
                .find("unknown key [calibration] los"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)config::parse(base + "[calibration]\nyaw_offsets = [0, 0]\n"); })
                .find("yaw_offsets must have 8 values"),
            std::string::npos);
  // A calibration's own output parses as [calibration] (so a config can include it).
  CalibrationResult r;
  r.n = 8;
  r.estimate.link_length = 0.07;
  r.estimate.yaw_offsets = {0.01, 0.02, 0.03, 0.04, 0, 0, 0, 0};
  r.estimate.head_body << -0.03, 0.001, 0.02;
  r.yaw_offsets_sigma = {0, 0.001, 0.001, 0.001, 0, 0, 0, 0};
  r.head_gauge = "head_body_yaw";
  r.tail_gauge = "tail_body_yaw";
  r.frames_used = 10;
  std::ostringstream out;
  write_calibration_toml(out, r, "test");
  const auto again = config::parse(base + out.str()).calibration;
  EXPECT_DOUBLE_EQ(again.link_length, 0.07);
  EXPECT_DOUBLE_EQ(again.yaw_offsets[3], 0.04);
  EXPECT_DOUBLE_EQ(again.head_body[0], -0.03);
}

}  // namespace
