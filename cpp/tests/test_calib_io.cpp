// Calibration inputs: the Motive CSV parser, the joint log parser, the [mocap] / [calibration] config and the
// errors for bad files (each must name the problem); the writers of `snake-bringup record`, read back by the parsers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "snakecpp/calib/calibration.hpp"
#include "snakecpp/calib/cli.hpp"
#include "snakecpp/calib/joint_log_writer.hpp"
#include "snakecpp/calib/motive_csv_writer.hpp"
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


// ---- the writers of snake-bringup record: what they write, the readers read back -----------------------------------

TEST(CalibWriters, MotiveTakeRoundTripsThroughTheReaderWithUntrackedFrames) {
  std::ostringstream out;
  MotiveCsvWriter w(out, {"snake_head", 3}, {"snake_tail", 7});
  // Level bodies at known floor poses in Motive's Y-up frame; frame 2 has the head untracked, frame 3 the tail,
  // frame 4 both; frame 6 is missing (a gap in the stream's numbering).
  const double yaws[] = {0.3, -2.9, 1.2, 0.0, 3.1, -0.7, 2.2};
  std::vector<mocap::FloorPose> heads, tails;
  int written = 0;
  for (int k = 0; k < 7; ++k) {
    if (k == 6) continue;
    const mocap::FloorPose h{0.5 + 0.01 * k, -0.25 + 0.002 * k, yaws[k]};
    const mocap::FloorPose t{-1.1 + 0.003 * k, 2.4 - 0.01 * k, -yaws[k] / 2};
    heads.push_back(h);
    tails.push_back(t);
    const mocap::MotivePose mh = mocap::motive_pose(h, 0.07, "y"), mt = mocap::motive_pose(t, 0.05, "y");
    ASSERT_TRUE(w.frame(k, 0.0123 + k / 120.0, (k == 2 || k == 4) ? nullptr : &mh, (k == 3 || k == 4) ? nullptr : &mt));
    ++written;
  }
  // What the writer refuses: a time that does not increase as written, a non-finite time or pose.
  const mocap::MotivePose ok = mocap::motive_pose({0, 0, 0}, 0.05, "y");
  mocap::MotivePose bad = ok;
  bad.position[1] = NAN;
  EXPECT_FALSE(w.frame(9, 0.0123 + 5 / 120.0, &ok, &ok));
  EXPECT_FALSE(w.frame(9, 0.0123 + 5 / 120.0 + 4e-7, &ok, &ok));  // the same microsecond
  EXPECT_FALSE(w.frame(9, NAN, &ok, &ok));
  EXPECT_FALSE(w.frame(9, 1.0, &bad, &ok));
  EXPECT_EQ(w.rows(), written);

  const std::string text = out.str();
  EXPECT_EQ(text.rfind("Format Version,1.25,", 0), 0u);
  MocapConfig mc;
  mc.head_body = "snake_head";
  mc.tail_body = "snake_tail";
  const MotiveTake take = parse_take(text, mc);
  EXPECT_EQ(take.format_version, "1.25");
  EXPECT_EQ(take.length_units, "Meters");
  EXPECT_EQ(take.rigid_bodies, (std::vector<std::string>{"snake_head", "snake_tail"}));
  ASSERT_EQ(take.time.size(), 6u);
  ASSERT_EQ(take.head.valid.size(), 6u);
  for (std::size_t r = 0; r < 6; ++r) {
    const int k = static_cast<int>(r);  // rows 0..5 are frames 0..5
    EXPECT_NEAR(take.time[r], 0.0123 + k / 120.0, 6e-7) << r;
    EXPECT_EQ(take.head.valid[r], (k == 2 || k == 4) ? 0 : 1) << r;
    EXPECT_EQ(take.tail.valid[r], (k == 3 || k == 4) ? 0 : 1) << r;
    if (take.head.valid[r]) {
      EXPECT_NEAR(take.head.x[r], heads[r].x, 6e-7);
      EXPECT_NEAR(take.head.y[r], heads[r].y, 6e-7);
      EXPECT_NEAR(std::remainder(take.head.yaw[r] - heads[r].yaw, 2 * kPi<double>), 0.0, 1e-8);
    } else {
      EXPECT_TRUE(std::isnan(take.head.x[r]));
    }
    if (take.tail.valid[r]) {
      EXPECT_NEAR(take.tail.x[r], tails[r].x, 6e-7);
      EXPECT_NEAR(take.tail.y[r], tails[r].y, 6e-7);
      EXPECT_NEAR(std::remainder(take.tail.yaw[r] - tails[r].yaw, 2 * kPi<double>), 0.0, 1e-8);
    }
  }
  // The Frame column keeps the stream's numbering (a gap stays a gap); the untracked rows have 7 blank cells.
  EXPECT_NE(text.find("\n5,"), std::string::npos);
  EXPECT_EQ(text.find("\n6,"), std::string::npos);
  EXPECT_NE(text.find("\n4,0.045633,,,,,,,,,,,,,,\n"), std::string::npos) << text;
}

TEST(CalibWriters, MotiveTakeOfAZUpStreamReadsWithUpAxisZ) {
  std::ostringstream out;
  MotiveCsvWriter w(out, {"head", 1}, {"tail", 2});
  const mocap::FloorPose h{0.2, 0.3, 0.4}, t{-0.2, -0.3, -1.4};
  const mocap::MotivePose mh = mocap::motive_pose(h, 0.05, "z"), mt = mocap::motive_pose(t, 0.05, "z");
  ASSERT_TRUE(w.frame(0, 0.5, &mh, &mt));
  MocapConfig mc;
  mc.up_axis = "z";
  const MotiveTake take = parse_take(out.str(), mc);
  ASSERT_EQ(take.time.size(), 1u);
  EXPECT_NEAR(take.head.x[0], 0.2, 1e-9);
  EXPECT_NEAR(take.head.y[0], 0.3, 1e-9);
  EXPECT_NEAR(take.head.yaw[0], 0.4, 1e-8);
  EXPECT_NEAR(take.tail.yaw[0], -1.4, 1e-8);
}

TEST(CalibWriters, JointLogRoundTripsThroughTheReader) {
  const int n = 3, joints = 2 * n - 1;
  std::ostringstream out;
  JointLogWriter w(out, joints);
  std::vector<std::vector<double>> rows;
  for (int k = 0; k < 4; ++k) {
    std::vector<double> q(joints);
    for (int s = 0; s < joints; ++s) q[s] = 0.1 * (s + 1) * std::sin(0.7 * k + s) - (s % 2 ? 0.0 : 0.05);
    rows.push_back(q);
    ASSERT_TRUE(w.row(0.02 * k + 0.0031, q));
  }
  EXPECT_FALSE(w.row(0.02 * 3 + 0.0031, rows[0]));  // time does not increase
  EXPECT_FALSE(w.row(1.0, std::vector<double>(joints, NAN)));
  EXPECT_THROW(w.row(2.0, std::vector<double>(joints + 1, 0.0)), std::invalid_argument);
  EXPECT_EQ(w.rows(), 4);
  const std::string text = out.str();
  EXPECT_EQ(text.substr(0, text.find('\n')), "t,joint_1,joint_2,joint_3,joint_4,joint_5");
  const JointLog log = parse_log(text, n);
  EXPECT_EQ(log.layout, "joint");
  EXPECT_EQ(log.skipped, 0);
  ASSERT_EQ(log.t.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(log.t[k], 0.02 * k + 0.0031, 1e-9);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(log.yaw[k][i], rows[k][2 * i], 1e-9) << k << " " << i;  // odd = yaw
    const double pmax = std::max(std::abs(rows[k][1]), std::abs(rows[k][3]));
    EXPECT_NEAR(log.max_abs_pitch[k], pmax, 1e-9);
  }
}

TEST(CalibCli, EveryValueFlagSetsItsOwnFieldAndNoSwitchSetsOne) {
  // detail::value_field is the one map from flag names to fields, for parsing and for the required check: a flag
  // added to cli_flags() without a field would be refused as unknown, and a required one never checked.
  calib::CliOptions o;
  std::set<const std::string*> fields;
  for (const auto& f : calib::cli_flags()) {
    const std::string* field = calib::detail::value_field(o, f.name);
    if (f.metavar) {
      ASSERT_NE(field, nullptr) << f.name;
      EXPECT_TRUE(fields.insert(field).second) << f.name << " shares a field";
    } else {
      EXPECT_EQ(field, nullptr) << f.name;
      EXPECT_FALSE(f.required) << f.name;
    }
  }
  std::ostringstream out, err;
  const std::vector<std::string> args = {"--out", "c.toml", "--config", "r.toml", "--residuals", "res.csv",
                                         "--joints", "j.csv", "--mocap", "m.csv", "--quiet"};
  ASSERT_EQ(calib::parse_cli(args, o, out, err, "snake-calibrate"), -1) << err.str();
  EXPECT_EQ(o.config, "r.toml");
  EXPECT_EQ(o.mocap, "m.csv");
  EXPECT_EQ(o.joints, "j.csv");
  EXPECT_EQ(o.out, "c.toml");
  EXPECT_EQ(o.residuals, "res.csv");
  EXPECT_TRUE(o.quiet);
  EXPECT_FALSE(o.force);
  calib::CliOptions missing;
  EXPECT_EQ(calib::parse_cli({"--config", "r.toml", "--mocap", "m.csv", "--out", "c.toml"}, missing, out, err,
                             "snake-calibrate"),
            2);
  EXPECT_NE(err.str().find("snake-calibrate: error: --joints is required"), std::string::npos) << err.str();
}

}  // namespace
