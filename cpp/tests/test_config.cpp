// The TOML config: the paper's defaults, and errors that name the key and the range.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "snakecpp/io/config/config.hpp"

using namespace snakecpp::config;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, DefaultsAreThePapersValues) {
  const Config c = parse("");
  EXPECT_EQ(c.robot.n, 9);
  EXPECT_DOUBLE_EQ(c.robot.link_length, 0.0685);
  EXPECT_DOUBLE_EQ(c.control.gains.Kp(3), 4.0);
  EXPECT_DOUBLE_EQ(c.control.gains.kv, 2.0);
  EXPECT_DOUBLE_EQ(c.control.gains.ku(1), 0.8);
  EXPECT_DOUBLE_EQ(c.control.gains.km(1), 1.0);
  EXPECT_DOUBLE_EQ(c.control.gains.u_lim, 4.0);
  EXPECT_DOUBLE_EQ(c.control.dt, 0.05);
  EXPECT_DOUBLE_EQ(c.control.t_sigma, 2.0);
  EXPECT_EQ(c.modes.rules.n_g, 4);
  EXPECT_EQ(c.wheel(), 8);
  EXPECT_EQ(c.steps(), 2400);
  EXPECT_EQ(c.initial.phi.size(), 9u);
  EXPECT_DOUBLE_EQ(c.target.w_e[2], snakecpp::kPi<double> / 2);
}

TEST(Config, ErrorsNameTheKeyAndTheRange) {
  EXPECT_EQ(error_of("[robot]\nn = 2\n"), "config: [robot] n = 2 is out of range: need 4 <= n <= 32");
  EXPECT_NE(error_of("[robot]\nlink = 2\n").find("unknown key [robot] link"), std::string::npos);
  EXPECT_NE(error_of("[robt]\n").find("unknown section [robt]"), std::string::npos);
  EXPECT_NE(error_of("[control]\nKp = [1, 2]\n").find("[control] Kp must have 6 values"), std::string::npos);
  EXPECT_NE(error_of("[control]\nkv = -1\n").find("[control] kv = -1 is out of range: need 0 <= kv"),
            std::string::npos);
  EXPECT_NE(error_of("[control]\ndt = nan\n").find("[control] dt"), std::string::npos);
  EXPECT_NE(error_of("[control]\nwheel = 9\n").find("[control] wheel = 9 is out of range"), std::string::npos);
  EXPECT_NE(error_of("[robot]\nn = 8\n").find("[initial] phi is required"), std::string::npos);
  EXPECT_NE(error_of("[initial]\nphi = [0.0]\n").find("[initial] phi must have 9 values"), std::string::npos);
  EXPECT_NE(error_of("[target]\ntype = \"circle\"\n").find("[target] type = \"circle\" is not allowed"),
            std::string::npos);
  EXPECT_NE(error_of("[target]\ntype = \"waypoints\"\ntimes = [1.0, 0.5]\npoints = [[0,0,0,0,0,0],[0,0,0,0,0,0]]\n")
                .find("strictly increasing"),
            std::string::npos);
  EXPECT_NE(error_of("[modes]\nn_g = 6\n").find("leave no mode"), std::string::npos);
  EXPECT_NE(error_of("[control\n").find("<string>:1"), std::string::npos);
}

// [object] place: "world" (x, y as given) unless a config asks for "body"; gap only with "body", within its range.
TEST(Config, ObjectPlaceAndGap) {
  const Config world = parse("[object]\nx = 0.41\ny = 0.333\n");
  EXPECT_EQ(world.object.place, "world");
  const Config body = parse("[object]\nplace = \"body\"\ngap = 0.005\n");
  EXPECT_EQ(body.object.place, "body");
  EXPECT_DOUBLE_EQ(body.object.gap, 0.005);
  EXPECT_EQ(error_of("[object]\nplace = \"body\"\ngap = 0.1\n"),
            "config: [object] gap = 0.1 is out of range: need 0 <= gap <= 0.05");
  EXPECT_NE(error_of("[object]\nplace = \"wall\"\n").find("[object] place = \"wall\" is not allowed: need one of "
                                                          "\"world\", \"body\""),
            std::string::npos);
  EXPECT_NE(error_of("[object]\ngap = 0.01\n").find("[object] gap applies to place = \"body\" only"),
            std::string::npos);
}

TEST(Config, ScalarKpAndWaypoints) {
  const Config c = parse(
      "[control]\nKp = 3\n[target]\ntype = \"waypoints\"\ntimes = [10.0, 20.0]\n"
      "points = [[0,0,0,0,0,0],[1,1,1,1,1,1]]\n");
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(c.control.gains.Kp(i), 3.0);
  EXPECT_DOUBLE_EQ(c.duration(), 20.0);
  EXPECT_EQ(c.steps(), 400);
}

// One schema for every section: a key unknown to it is refused, naming it, in every section; a key that moved names
// its new place; the 3D model's own keys are refused for the planar model and the other way round.
TEST(ConfigSchema, EverySectionRefusesAnUnknownKey) {
  for (const auto& section : sections()) {
    const std::string extra = section == "spatial" ? "pitch = [0, 0, 0, 0, 0, 0]\n" : "";
    const std::string e = error_of("[" + section + "]\n" + extra + "bogus_key = 1\n");
    EXPECT_NE(e.find("[" + section + "] bogus_key"), std::string::npos) << section << ": " << e;
  }
}

TEST(ConfigSchema, MovedKeysNameTheirNewPlace) {
  EXPECT_NE(error_of("[engine]\nsupport_margin = 0.01\n").find("use [modes] min_support_margin"), std::string::npos);
  EXPECT_NE(error_of("[engine]\nseed = 3\n").find("use [mocap] seed"), std::string::npos);
  EXPECT_NE(error_of("[engine]\nlink_mass = 0.2\n").find("use [robot] link_mass"), std::string::npos);
  EXPECT_NE(error_of("[engine]\nkm = [0.3, 1.0]\n").find("use [control] km"), std::string::npos);
  EXPECT_NE(error_of("[mocap]\nnoise = 0.001\n").find("use [mocap] noise_position"), std::string::npos);
  EXPECT_NE(error_of("[mocap]\nangle_noise = 0.001\n").find("use [mocap] noise_yaw"), std::string::npos);
  // The set-down at a switch moved to [modes] (snake-controller reads it), for either model.
  EXPECT_NE(error_of("[engine]\nset_down_first = 0.1\n").find("[engine] set_down_first is no longer read here: use "
                                                              "[modes] set_down"),
            std::string::npos);
  const std::string spatial = "[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n";
  EXPECT_NE(error_of(spatial + "[engine]\nset_down_first = 0.1\n").find("use [modes] set_down"), std::string::npos);
}

// [modes] set_down: 0 by default, read by both models (the firmware is planar, the handcart bench 3D), 0..0.5 s.
TEST(ConfigSchema, SetDownIsAModesKeyOfBothModels) {
  EXPECT_EQ(parse("").modes.set_down, 0.0);
  EXPECT_DOUBLE_EQ(parse("[modes]\nset_down = 0.1\n").modes.set_down, 0.1);
  EXPECT_DOUBLE_EQ(parse("[spatial]\npitch = [0, 0, 0, 0, 0, 0]\n[modes]\nset_down = 0.2\n")
                       .modes.set_down,
                   0.2);
  const std::string e = error_of("[modes]\nset_down = 0.6\n");
  EXPECT_NE(e.find("[modes] set_down"), std::string::npos) << e;
  EXPECT_NE(e.find("0.5"), std::string::npos) << e;
  EXPECT_NE(error_of("[modes]\nset_down = -0.1\n").find("[modes] set_down"), std::string::npos);
}

TEST(ConfigSchema, KeysOfTheOtherModelOrTargetTypeAreRefused) {
  EXPECT_NE(error_of("[modes]\npin_ends = true\n").find("3D model only"), std::string::npos);
  EXPECT_NE(error_of("[engine]\ntail_feedback = \"mocap\"\n").find("3D model only"), std::string::npos);
  EXPECT_NE(error_of("[target]\ntype = \"handcart\"\n").find("needs the 3D model"), std::string::npos);
  EXPECT_NE(error_of("[target]\ntype = \"waypoints\"\nw_e = [0,0,0,0,0,0]\ntimes = [1.0]\npoints = [[0,0,0,0,0,0]]\n")
                .find("[target] w_e applies to type = \"linear\""),
            std::string::npos);
  EXPECT_NE(error_of("[modes]\nsupport_margin_predict = true\n").find("needs min_support_margin"), std::string::npos);
}

// Every size a config sets is bounded, naming its key: the step count (no int overflow, no unbounded run) and the
// prediction horizon.
TEST(ConfigSchema, SizesAreBounded) {
  EXPECT_NE(error_of("[control]\nduration = 214748374.8\n").find("[control] duration / dt"), std::string::npos);
  EXPECT_NE(error_of("[control]\nduration = 1e12\n").find("need <= 10000000"), std::string::npos);
  EXPECT_NE(error_of("[control]\ndt = 1e-9\nt_sigma = 1e-9\nduration = 10\n").find("steps is out of range"),
            std::string::npos);
  EXPECT_NE(error_of("[control]\ndt = 0.001\nt_sigma = 1\nhorizon = 20\n").find("[control] horizon / dt"),
            std::string::npos);
  EXPECT_NE(error_of("[control]\nduration = 0.001\n").find("no step"), std::string::npos);
}

TEST(ConfigSchema, OverridesAreCheckedLikeTheFile) {
  const Config c = parse("", "", {{"control.kv", "0.5"}, {"target.t_end", "60"}});
  EXPECT_DOUBLE_EQ(c.control.gains.kv, 0.5);
  EXPECT_EQ(c.steps(), 1200);
  try {
    parse("", "", {{"control.kv", "-1"}});
    ADD_FAILURE() << "a bad override was taken";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("[control] kv = -1 is out of range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse("", "", {{"kv", "0.5"}}), ConfigError);               // not section.key
  EXPECT_THROW(parse("", "", {{"control.kv", "0.5 0.6"}}), ConfigError);   // not a TOML value
  EXPECT_THROW(parse("", "", {{"control.bogus", "1"}}), ConfigError);      // unknown, as in a file
}

TEST(ConfigSchema, ReplaceDropsAnIncludedTable) {
  const std::string dir = ::testing::TempDir() + "cfg_replace";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/base.toml") << "[target]\ntype = \"linear\"\nt_end = 30.0\nw_e = [0,0,0,0,0,0]\n";
  const std::string way = "type = \"waypoints\"\ntimes = [5.0]\npoints = [[0,0,0,0,0,0]]\n";
  // Merged key by key, the included w_e and t_end stay, and they do not go with waypoints ...
  std::ofstream(dir + "/merge.toml") << "include = [\"base.toml\"]\n[target]\n" << way;
  EXPECT_THROW(load_file(dir + "/merge.toml"), ConfigError);
  // ... replaced, the included [target] is gone.
  std::ofstream(dir + "/replace.toml") << "include = [\"base.toml\"]\nreplace = [\"target\"]\n[target]\n" << way;
  EXPECT_DOUBLE_EQ(load_file(dir + "/replace.toml").duration(), 5.0);
  std::ofstream(dir + "/nothing.toml") << "include = [\"base.toml\"]\nreplace = [\"modes\"]\n";
  EXPECT_THROW(load_file(dir + "/nothing.toml"), ConfigError);
}

TEST(ConfigSchema, IncludeMustBeARegularFile) {
  const std::string dir = ::testing::TempDir() + "cfg_include";
  std::filesystem::create_directories(dir + "/sub");
  std::ofstream(dir + "/a.toml") << "include = [\"sub\"]\n";
  try {
    load_file(dir + "/a.toml");
    ADD_FAILURE() << "a directory was included";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
}

// The schema is the readers run on an empty document: it lists every section's keys with their defaults, and the
// defaults are the ones parse("") applies.
TEST(ConfigSchema, DescribesEveryKeyWithTheDefaultsTheParserApplies) {
  const Schema s = schema();
  auto find = [&](const std::string& section, const std::string& key) -> const KeyInfo* {
    for (const auto& k : s)
      if (k.section == section && k.key == key) return &k;
    return nullptr;
  };
  for (const auto& section : sections()) {
    bool any = false;
    for (const auto& k : s) any = any || k.section == section;
    EXPECT_TRUE(any) << "no key of [" << section << "] in the schema";
  }
  ASSERT_NE(find("control", "kv"), nullptr);
  EXPECT_EQ(find("control", "kv")->fallback, TableReader::fmt(parse("").control.gains.kv));
  ASSERT_NE(find("robot", "n"), nullptr);
  EXPECT_EQ(find("robot", "n")->allowed, "4 <= n <= 32");
  ASSERT_NE(find("spatial", "n_h"), nullptr);
  EXPECT_EQ(find("spatial", "n_h")->models, "spatial");
  ASSERT_NE(find("modes", "head_link_in_run"), nullptr);
  ASSERT_NE(find("bus", "ids"), nullptr);
  ASSERT_NE(find("calibration", "hold"), nullptr);
  ASSERT_NE(find("mocap", "latency"), nullptr);
  for (const auto& k : s) EXPECT_FALSE(k.doc.empty()) << "[" << k.section << "] " << k.key << " has no meaning";
}
