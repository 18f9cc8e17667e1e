// NatNet: the packet readers against packets built here field by field from the published layout (not with the
// project's writer), the writer's packets read back for every version, every truncation and forged count
// rejected, no allocation in the frame reader, and the client against the stream server on a localhost socket.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "snakecpp/mocap/motive_frame.hpp"
#include "snakecpp/natnet/client.hpp"
#include "snakecpp/natnet/frame_of_data.hpp"
#include "snakecpp/natnet/model_definitions.hpp"
#include "snakecpp/natnet/server_info.hpp"
#include "snakecpp/natnet/stream_server.hpp"

namespace {
using namespace snakecpp::natnet;
using Bytes = std::vector<std::uint8_t>;

// A hand-rolled little-endian builder, independent of natnet/byte_writer.hpp.
template <typename T>
void put(Bytes& b, T v) {
  std::uint8_t raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));  // x86 and ARM Linux are little endian, as the wire
  b.insert(b.end(), raw, raw + sizeof(T));
}
void put_str(Bytes& b, const char* s) { b.insert(b.end(), s, s + std::strlen(s) + 1); }
void put_rigid_body(Bytes& b, std::int32_t id, float x, float y, float z, float qy, float qw, std::int16_t params) {
  put<std::int32_t>(b, id);
  put(b, x), put(b, y), put(b, z);
  put(b, 0.f), put(b, qy), put(b, 0.f), put(b, qw);
  put(b, 0.0005f);          // mean marker error
  put<std::int16_t>(b, params);
}

/// A frame payload with one marker set of 2 markers, 1 legacy marker, rigid bodies 7 (tracked) and 9
/// (untracked), one skeleton of one bone, one labeled marker, one force plate of 2 channels, one device, and
/// the suffix. `v41`: the 4.1 layout (byte counts and assets, precision timestamp).
Bytes frame_payload(bool v41) {
  Bytes b;
  put<std::int32_t>(b, 1234);  // frame number
  auto section = [&](std::int32_t count, const Bytes& elements) {
    put(b, count);
    if (v41) put<std::int32_t>(b, static_cast<std::int32_t>(elements.size()));
    b.insert(b.end(), elements.begin(), elements.end());
  };
  Bytes e;
  put_str(e, "ms");
  put<std::int32_t>(e, 2);
  for (int k = 0; k < 6; ++k) put(e, 0.1f * static_cast<float>(k));
  section(1, e);
  e.clear();
  put(e, 1.f), put(e, 2.f), put(e, 3.f);
  section(1, e);
  e.clear();
  put_rigid_body(e, 7, 0.5f, 0.05f, -0.25f, 0.38268343f, 0.92387953f, 1);  // 45 degrees about +Y
  put_rigid_body(e, 9, 1.f, 1.f, 1.f, 0.f, 1.f, 0);
  section(2, e);
  e.clear();
  put<std::int32_t>(e, 3);
  put<std::int32_t>(e, 1);
  put_rigid_body(e, (3 << 16) | 1, 0, 0, 0, 0, 1, 1);
  section(1, e);
  if (v41) {  // one asset: one rigid body, one marker
    e.clear();
    put<std::int32_t>(e, 5);
    put<std::int32_t>(e, 1);
    put_rigid_body(e, 51, 0, 0, 0, 0, 1, 1);
    put<std::int32_t>(e, 1);
    put<std::int32_t>(e, 52), put(e, 0.f), put(e, 0.f), put(e, 0.f), put(e, 0.01f);
    put<std::int16_t>(e, 0), put(e, 0.f);
    section(1, e);
  }
  e.clear();
  put<std::int32_t>(e, 77), put(e, 0.f), put(e, 0.f), put(e, 0.f), put(e, 0.014f);
  put<std::int16_t>(e, 0), put(e, 0.0001f);
  section(1, e);
  e.clear();
  put<std::int32_t>(e, 1), put<std::int32_t>(e, 2);
  for (int c = 0; c < 2; ++c) put<std::int32_t>(e, 1), put(e, 9.81f);
  section(1, e);
  e.clear();
  put<std::int32_t>(e, 2), put<std::int32_t>(e, 1), put<std::int32_t>(e, 3);
  put(e, 1.f), put(e, 2.f), put(e, 3.f);
  section(1, e);
  put<std::uint32_t>(b, 0x01020304), put<std::uint32_t>(b, 5);
  put(b, 12.5);                                       // timestamp [s]
  put<std::uint64_t>(b, 1000000), put<std::uint64_t>(b, 1020000), put<std::uint64_t>(b, 1045000);
  if (v41) put<std::uint32_t>(b, 1700000000), put<std::uint32_t>(b, 123);
  put<std::int16_t>(b, 0x02);
  put<std::int32_t>(b, 0);                            // end-of-data tag
  return b;
}

TEST(ReadFrameOfData, ReadsAHandBuiltFrameOfEveryVersion) {
  for (const Version v : {Version{3, 0}, Version{3, 1}, Version{4, 0}, Version{4, 1}, Version{4, 2}}) {
    SCOPED_TRACE(std::to_string(v.major) + "." + std::to_string(v.minor));
    const Bytes p = frame_payload(v.at_least(4, 1));
    FrameOfData f;
    ASSERT_EQ(read_frame_of_data(p.data(), p.size(), v, f), nullptr);
    EXPECT_EQ(f.frame, 1234);
    ASSERT_EQ(f.body_count, 2);
    const RigidBodyPose* b = f.find(7);
    ASSERT_NE(b, nullptr);
    EXPECT_TRUE(b->tracking_valid);
    EXPECT_FLOAT_EQ(b->position[0], 0.5f);
    EXPECT_FLOAT_EQ(b->position[2], -0.25f);
    EXPECT_FLOAT_EQ(b->orientation[1], 0.38268343f);
    EXPECT_FALSE(f.find(9)->tracking_valid);
    EXPECT_EQ(f.find(51), nullptr);  // an asset's body is not a top-level rigid body
    EXPECT_DOUBLE_EQ(f.timestamp, 12.5);
    EXPECT_EQ(f.params, 0x02);
    EXPECT_NEAR(f.latency(1000000), 0.045, 1e-12);  // (1045000 - 1000000) ticks at 1 MHz
    EXPECT_EQ(f.precision_seconds, v.at_least(4, 1) ? 1700000000u : 0u);
    // The floor pose of the body (Motive Y-up): x = X, y = -Z, yaw 45 degrees.
    const double pos[3] = {b->position[0], b->position[1], b->position[2]};
    const double q[4] = {b->orientation[0], b->orientation[1], b->orientation[2], b->orientation[3]};
    const snakecpp::mocap::FloorPose fp = snakecpp::mocap::floor_pose(pos, q, "y");
    EXPECT_NEAR(fp.x, 0.5, 1e-7);
    EXPECT_NEAR(fp.y, 0.25, 1e-7);
    EXPECT_NEAR(fp.yaw, M_PI / 4, 1e-6);
  }
}

TEST(ReadFrameOfData, RejectsEveryTruncationAndPaddingOfItsSections) {
  for (const Version v : {Version{3, 0}, Version{4, 1}}) {
    const Bytes p = frame_payload(v.at_least(4, 1));
    FrameOfData f;
    // The end-of-data tag is optional: every cut before it, into the params, must fail.
    for (std::size_t n = 0; n + 4 < p.size(); ++n)
      EXPECT_NE(read_frame_of_data(p.data(), n, v, f), nullptr) << "cut at " << n << " of " << p.size();
  }
}

TEST(ReadFrameOfData, RejectsForgedCountsAndByteCounts) {
  Bytes p = frame_payload(true);
  FrameOfData f;
  Bytes forged = p;
  const std::int32_t huge = 0x7fffffff;
  std::memcpy(forged.data() + 4, &huge, 4);  // marker-set count
  ASSERT_NE(read_frame_of_data(forged.data(), forged.size(), Version{4, 1}, f), nullptr);
  EXPECT_STREQ(read_frame_of_data(forged.data(), forged.size(), Version{4, 1}, f), "count out of range");
  forged = p;
  const std::int32_t negative = -1;
  std::memcpy(forged.data() + 4, &negative, 4);
  EXPECT_STREQ(read_frame_of_data(forged.data(), forged.size(), Version{4, 1}, f), "count out of range");
  forged = p;
  std::int32_t bytes = 0;
  std::memcpy(&bytes, forged.data() + 8, 4);  // marker-set byte count, one more than its elements
  ++bytes;
  std::memcpy(forged.data() + 8, &bytes, 4);
  EXPECT_STREQ(read_frame_of_data(forged.data(), forged.size(), Version{4, 1}, f),
               "section byte count disagrees with its elements");
  // A 4.1 frame read as 4.0, and the other way round, does not parse.
  EXPECT_NE(read_frame_of_data(p.data(), p.size(), Version{4, 0}, f), nullptr);
  const Bytes p30 = frame_payload(false);
  EXPECT_NE(read_frame_of_data(p30.data(), p30.size(), Version{4, 1}, f), nullptr);
  EXPECT_STREQ(read_frame_of_data(p30.data(), p30.size(), Version{2, 9}, f), "NatNet version before 3.0");
}

TEST(ReadFrameOfData, SurvivesRandomMutationsWithinTheBuffer) {
  // Every byte flip and random overwrite either parses or is rejected; the reader never leaves the buffer (a
  // heap copy of exactly the packet's size, so that a sanitizer build would see an overread).
  std::mt19937 rng(5);
  const Bytes base = frame_payload(true);
  int rejected = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Bytes p = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) p[rng() % p.size()] = static_cast<std::uint8_t>(rng());
    p.resize(rng() % 8 == 0 ? rng() % p.size() : p.size());
    FrameOfData f;
    rejected += read_frame_of_data(p.data(), p.size(), Version{4, 1}, f) != nullptr ? 1 : 0;
    ASSERT_LE(f.body_count, FrameOfData::kCapacity);
  }
  EXPECT_GT(rejected, 1000);  // the mutations do reach the checks
}

TEST(ReadFrameOfData, KeepsTheFirstBodiesUpToItsCapacityAndCountsTheRest) {
  const int n = FrameOfData::kCapacity + 3;
  Bytes p;
  put<std::int32_t>(p, 1);
  put<std::int32_t>(p, 0), put<std::int32_t>(p, 0);  // no marker sets, no legacy markers (3.0: no byte counts)
  put<std::int32_t>(p, n);
  for (int k = 0; k < n; ++k) put_rigid_body(p, 100 + k, 0, 0, 0, 0, 1, 1);
  for (int s = 0; s < 4; ++s) put<std::int32_t>(p, 0);  // skeletons, labeled markers, force plates, devices
  for (int s = 0; s < 2; ++s) put<std::uint32_t>(p, 0);
  put(p, 0.0);
  for (int s = 0; s < 3; ++s) put<std::uint64_t>(p, 0);
  put<std::int16_t>(p, 0);
  FrameOfData f;
  ASSERT_EQ(read_frame_of_data(p.data(), p.size(), Version{3, 0}, f), nullptr);
  EXPECT_EQ(f.body_count, FrameOfData::kCapacity);
  EXPECT_EQ(f.bodies_dropped, 3);
  EXPECT_NE(f.find(100 + FrameOfData::kCapacity - 1), nullptr);
  EXPECT_EQ(f.find(100 + FrameOfData::kCapacity), nullptr);
}

TEST(ReadFrameOfData, DoesNotAllocate) {
  const Bytes p = frame_payload(true);
  FrameOfData f;
  const long before = snakecpp::test::allocations();
  for (int k = 0; k < 100; ++k) ASSERT_EQ(read_frame_of_data(p.data(), p.size(), Version{4, 1}, f), nullptr);
  EXPECT_EQ(snakecpp::test::allocations() - before, 0);
  std::vector<int> v(3);  // the counter is live
  EXPECT_GT(snakecpp::test::allocations() - before, 0);
}

TEST(WriteFrameOfData, ReadsBackInEveryVersionWithThePublishedSizes) {
  FrameOfData f;
  f.frame = 42;
  f.body_count = 1;
  f.bodies[0].id = 1;
  f.bodies[0].position[0] = 0.25f;
  f.bodies[0].orientation[3] = 1;
  f.bodies[0].tracking_valid = true;
  f.timestamp = 3.5;
  f.stamp_mid_exposure = 100;
  f.stamp_transmit = 200;
  for (const Version v : {Version{3, 0}, Version{3, 1}, Version{4, 0}, Version{4, 1}}) {
    Bytes out;
    write_frame_of_data(out, f, v);
    MessageHeader h;
    ASSERT_TRUE(read_header(out.data(), out.size(), h));
    EXPECT_EQ(h.id, MessageId::kFrameOfData);
    // One rigid body and nothing else: 116 payload bytes before 4.1, 160 from 4.1 (8 byte counts, the asset
    // section, the precision timestamp), as the layout tables add up.
    EXPECT_EQ(h.size, v.at_least(4, 1) ? 160 : 116);
    FrameOfData g;
    ASSERT_EQ(read_frame_of_data(out.data() + kHeaderSize, h.size, v, g), nullptr);
    EXPECT_EQ(g.frame, 42);
    ASSERT_EQ(g.body_count, 1);
    EXPECT_FLOAT_EQ(g.bodies[0].position[0], 0.25f);
    EXPECT_TRUE(g.bodies[0].tracking_valid);
    EXPECT_NEAR(g.latency(100), 1.0, 1e-12);
  }
}

TEST(ReadServerInfo, ReadsTheFullAndTheShortForm) {
  Bytes b(256, 0);
  std::memcpy(b.data(), "Motive", 6);
  for (std::uint8_t x : {3, 1, 0, 0}) b.push_back(x);  // app version
  for (std::uint8_t x : {4, 1, 0, 0}) b.push_back(x);  // NatNet version
  Bytes shortform = b;
  put<std::uint64_t>(b, 3312787);
  put<std::uint16_t>(b, 1511);
  b.push_back(1);
  for (std::uint8_t x : {239, 255, 42, 99}) b.push_back(x);
  ASSERT_EQ(b.size(), kServerInfoSize);
  ServerInfo info;
  ASSERT_EQ(read_server_info(b.data(), b.size(), info), nullptr);
  EXPECT_EQ(info.application, "Motive");
  EXPECT_TRUE(info.natnet == (Version{4, 1}));
  EXPECT_EQ(info.clock_frequency, 3312787u);
  EXPECT_EQ(info.data_port, 1511);
  EXPECT_TRUE(info.multicast);
  EXPECT_EQ(info.multicast_group[3], 99);
  ASSERT_EQ(read_server_info(shortform.data(), shortform.size(), info), nullptr);
  EXPECT_EQ(info.clock_frequency, 0u);
  EXPECT_NE(read_server_info(b.data(), 263, info), nullptr);
  Bytes out;
  write_server_info(out, info);
  EXPECT_EQ(out.size(), kHeaderSize + kServerInfoSize);
}

TEST(ReadModelDefinitions, FindsRigidBodiesAmongEveryDataSetType) {
  for (const Version v : {Version{3, 0}, Version{4, 0}, Version{4, 1}, Version{4, 2}}) {
    SCOPED_TRACE(std::to_string(v.major) + "." + std::to_string(v.minor));
    const bool sized = v.at_least(4, 1);
    Bytes b;
    int sets = 0;
    auto data_set = [&](std::int32_t type, const Bytes& d) {
      put(b, type);
      if (sized) put<std::int32_t>(b, static_cast<std::int32_t>(d.size()));
      b.insert(b.end(), d.begin(), d.end());
      ++sets;
    };
    auto rigid_body = [&](Bytes& d, const char* name, std::int32_t id, int markers) {
      put_str(d, name);
      put(d, id), put<std::int32_t>(d, -1);
      put(d, 0.f), put(d, 0.f), put(d, 0.f);
      if (v.at_least(4, 2)) put(d, 0.f), put(d, 0.f), put(d, 0.f), put(d, 1.f);
      put<std::int32_t>(d, markers);
      for (int m = 0; m < markers; ++m) put(d, 0.01f), put(d, 0.f), put(d, 0.f);
      for (int m = 0; m < markers; ++m) put<std::int32_t>(d, 0);
      if (v.at_least(4, 0))
        for (int m = 0; m < markers; ++m) put_str(d, "m");
    };
    Bytes d;
    put_str(d, "all"), put<std::int32_t>(d, 2), put_str(d, "a"), put_str(d, "b");
    data_set(0, d);
    d.clear();
    rigid_body(d, "head", 11, 3);
    data_set(1, d);
    d.clear();
    put_str(d, "skel"), put<std::int32_t>(d, 4), put<std::int32_t>(d, 1);
    rigid_body(d, "bone", (4 << 16) | 1, 0);
    data_set(2, d);
    d.clear();
    put<std::int32_t>(d, 1), put_str(d, "FP-1");
    for (int k = 0; k < 2 + 3 + 144 + 12; ++k) put(d, 0.f);
    put<std::int32_t>(d, 1), put<std::int32_t>(d, 0), put<std::int32_t>(d, 1), put_str(d, "Fz");
    data_set(3, d);
    d.clear();
    put<std::int32_t>(d, 2), put_str(d, "daq"), put_str(d, "SN"), put<std::int32_t>(d, 0), put<std::int32_t>(d, 0);
    put<std::int32_t>(d, 0);
    data_set(4, d);
    if (v.at_least(4, 0)) {
      d.clear();
      put_str(d, "cam");
      for (int k = 0; k < 7; ++k) put(d, 0.f);
      data_set(5, d);
    }
    if (sized) {  // a type this reader does not know, skipped by its byte count
      d.assign(13, 0xAB);
      data_set(42, d);
    }
    d.clear();
    rigid_body(d, "tail", 12, 0);
    data_set(1, d);
    Bytes payload;
    put<std::int32_t>(payload, sets);
    payload.insert(payload.end(), b.begin(), b.end());
    ModelDefinitions defs;
    ASSERT_EQ(read_model_definitions(payload.data(), payload.size(), v, defs), nullptr);
    EXPECT_EQ(defs.data_sets, sets);
    ASSERT_EQ(defs.rigid_bodies.size(), 2u);
    EXPECT_EQ(defs.find("head")->id, 11);
    EXPECT_EQ(defs.find("head")->markers, 3);
    EXPECT_EQ(defs.find("12")->name, "tail");
    EXPECT_EQ(defs.find("bone"), nullptr);  // skeleton bones are not rigid bodies
    EXPECT_EQ(defs.find("nope"), nullptr);
    for (std::size_t n = 0; n < payload.size(); ++n)
      ASSERT_NE(read_model_definitions(payload.data(), n, v, defs), nullptr) << "cut at " << n;
  }
}

TEST(ReadModelDefinitions, RejectsAnUnknownTypeBeforeVersion41) {
  Bytes p;
  put<std::int32_t>(p, 1), put<std::int32_t>(p, 42), put<std::int32_t>(p, 0);
  ModelDefinitions defs;
  EXPECT_STREQ(read_model_definitions(p.data(), p.size(), Version{4, 0}, defs),
               "unknown data set type before NatNet 4.1");
}

TEST(WriteModelDefinitions, ReadsBackInEveryVersion) {
  for (const Version v : {Version{3, 0}, Version{3, 1}, Version{4, 0}, Version{4, 1}}) {
    Bytes out;
    write_model_definitions(out, {{"head", 1}, {"tail", 2}}, v);
    MessageHeader h;
    ASSERT_TRUE(read_header(out.data(), out.size(), h));
    ModelDefinitions defs;
    ASSERT_EQ(read_model_definitions(out.data() + kHeaderSize, h.size, v, defs), nullptr);
    ASSERT_EQ(defs.rigid_bodies.size(), 2u);
    EXPECT_EQ(defs.find("tail")->id, 2);
  }
}

TEST(MotivePose, InvertsFloorPoseForBothUpAxes) {
  for (const char* up : {"y", "z"})
    for (double yaw : {-3.0, -1.0, 0.0, 0.7, 3.1}) {
      const snakecpp::mocap::FloorPose p{0.3, -1.2, yaw};
      const snakecpp::mocap::MotivePose m = snakecpp::mocap::motive_pose(p, 0.05, up);
      const snakecpp::mocap::FloorPose q = snakecpp::mocap::floor_pose(m.position, m.orientation, up);
      EXPECT_NEAR(q.x, p.x, 1e-12);
      EXPECT_NEAR(q.y, p.y, 1e-12);
      EXPECT_NEAR(q.yaw, yaw, 1e-12);
    }
}

// The client and the server on a localhost socket (any free command port).
struct ServerThread {
  StreamServer server;
  std::atomic<bool> run{true};
  std::atomic<int> frames{0};
  std::thread thread;
  /// `forge_at` > 0: after genuine frame `forge_at`, two forged frames: the frame number INT32_MAX with the head
  /// 50 m away, and the next number with the timestamp 1e308.
  explicit ServerThread(const StreamServerOptions& o, bool tracked = true, int forge_at = 0) : server(o) {
    thread = std::thread([this, tracked, forge_at] {
      FrameOfData f;
      f.body_count = 2;
      for (int b = 0; b < 2; ++b) {
        f.bodies[static_cast<std::size_t>(b)].id = b + 1;
        f.bodies[static_cast<std::size_t>(b)].tracking_valid = tracked;
      }
      while (run) {
        server.serve_commands(0.005);
        f.frame = ++frames;
        f.bodies[0].position[0] = 0.001f * static_cast<float>(f.frame);
        // One reading of the clock for both stamps, so that the latency is exactly 2 ms at 10 MHz: two readings were
        // 13 ticks apart under ASan, and the 1 us check of the latency failed on the fixture, not on the client.
        const auto now = server.ticks_now();
        f.stamp_mid_exposure = now - 20000;  // 2 ms before transmit
        f.stamp_transmit = now;
        server.send_frame(f);
        if (f.frame == forge_at) {
          FrameOfData forged = f;
          forged.frame = 0x7FFFFFFF;
          forged.bodies[0].position[0] = 50.0f;
          server.send_frame(forged);
          forged = f;
          forged.frame = f.frame + 1;
          forged.timestamp = 1e308;
          server.send_frame(forged);
        }
      }
    });
  }
  ~ServerThread() {
    run = false;
    thread.join();
  }
};

StreamServerOptions local_server(Version v) {
  StreamServerOptions o;
  o.command_port = 0;
  o.version = v;
  o.bodies = {{"head", 1}, {"tail", 2}};
  return o;
}

/// Calls `done()` every 5 ms until it returns true or `seconds` have passed, and returns its last answer: the
/// client's receive thread fills what `done` reads (a snapshot, a list of observed frames) at its own pace.
template <class Done>
bool poll_until(double seconds, Done done) {
  const double t_end = snakecpp::firmware::monotonic_now() + seconds;
  while (!done()) {
    if (snakecpp::firmware::monotonic_now() >= t_end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}
TEST(Client, ConnectsAndReceivesBothBodiesInUnicast) {
  for (const Version v : {Version{3, 0}, Version{4, 1}}) {
    ServerThread s(local_server(v));
    ClientOptions o;
    o.command_port = s.server.command_port();
    Client c(o);
    std::string why;
    ASSERT_TRUE(c.connect(2.0, nullptr, why)) << why;
    EXPECT_TRUE(c.server_info().natnet == v);
    EXPECT_EQ(c.body_id(0), 1);
    EXPECT_EQ(c.body_id(1), 2);
    ClientSnapshot snap;
    poll_until(2.0, [&] {
      c.snapshot(snap);
      return snap.accepted >= 20;
    });
    ASSERT_GE(snap.accepted, 20u);
    EXPECT_TRUE(snap.valid);
    EXPECT_EQ(snap.malformed, 0u);
    EXPECT_FLOAT_EQ(snap.body[0].position[0], 0.001f * static_cast<float>(snap.frame));
    EXPECT_NEAR(snap.latency, 0.002, 1e-6);
    // The snapshot is a copy under a lock: no allocation.
    const long before = snakecpp::test::allocations();
    for (int k = 0; k < 100; ++k) c.snapshot(snap);
    EXPECT_EQ(snakecpp::test::allocations() - before, 0);
  }
}

TEST(Client, NamesTheMissingBodyAndTheOnesTheServerHas) {
  StreamServerOptions so = local_server(Version{4, 1});
  so.bodies = {{"Head", 1}, {"cart", 3}};
  ServerThread s(so);
  ClientOptions o;
  o.command_port = s.server.command_port();
  Client c(o);
  std::string why;
  ASSERT_FALSE(c.connect(2.0, nullptr, why));
  EXPECT_EQ(why, "no rigid body \"head\" in the server's model definitions (rigid bodies: \"Head\" id 1 \"cart\" id 3)");
}

TEST(Client, TimesOutWithoutAServer) {
  StreamServerOptions so = local_server(Version{4, 1});
  int port = 0;
  {
    StreamServer probe(so);  // a free port, closed again: nobody answers there
    port = probe.command_port();
  }
  ClientOptions o;
  o.command_port = port;
  Client c(o);
  std::string why;
  const double t0 = snakecpp::firmware::monotonic_now();
  ASSERT_FALSE(c.connect(0.3, nullptr, why));
  EXPECT_LT(snakecpp::firmware::monotonic_now() - t0, 1.0);
  EXPECT_NE(why.find("no server info from 127.0.0.1:" + std::to_string(port)), std::string::npos) << why;
}

TEST(PoseGate, DoesNotAllocate) {
  // The gate runs on the receive threads for every packet (and shares nothing with the loop but a lock).
  snakecpp::mocap::PoseGate g;
  const long before = snakecpp::test::allocations();
  double p[3] = {0, 0, 0};
  for (std::uint32_t f = 1; f < 2000; ++f) {
    p[0] = (f % 7 == 0) ? 50.0 : 0.001 * f;  // every 7th a jump
    (void)g.check(f, 0.01 * f, 0.01 * f, p);
  }
  EXPECT_EQ(snakecpp::test::allocations() - before, 0);
}

TEST(Client, ForgedFramesCostOnlyThemselves) {
  // Issue 16: a frame number of INT32_MAX used to make every later genuine frame out of order. Now the pose gate
  // (mocap/pose_gate.hpp, the UDP source's) refuses it as a jump, the 1e308 timestamp is malformed, and the stream
  // goes on.
  // Frame 200 is about 1 s after the server starts (a frame per 5 ms): the client is connected by then.
  ServerThread s(local_server(Version{4, 1}), /*tracked=*/true, /*forge_at=*/200);
  ClientOptions o;
  o.command_port = s.server.command_port();
  Client c(o);
  std::string why;
  ASSERT_TRUE(c.connect(2.0, nullptr, why)) << why;
  ClientSnapshot snap;
  poll_until(10.0, [&] {
    c.snapshot(snap);
    return snap.frame > 240;
  });
  ASSERT_GT(snap.frame, 240) << snap.last_reject;
  EXPECT_EQ(snap.out_of_order, 0u);
  EXPECT_EQ(snap.jumps, 1u);
  EXPECT_EQ(snap.malformed, 1u);
  EXPECT_EQ(snap.reanchored, 0u);
  EXPECT_FLOAT_EQ(snap.body[0].position[0], 0.001f * static_cast<float>(snap.frame));
}

TEST(Client, CountsUntrackedFramesWithoutUsingThem) {
  ServerThread s(local_server(Version{4, 1}), /*tracked=*/false);
  ClientOptions o;
  o.command_port = s.server.command_port();
  Client c(o);
  std::string why;
  ASSERT_TRUE(c.connect(2.0, nullptr, why)) << why;
  ClientSnapshot snap;
  poll_until(2.0, [&] {
    c.snapshot(snap);
    return snap.untracked >= 10;
  });
  EXPECT_GE(snap.untracked, 10u);
  EXPECT_FALSE(snap.valid);
  EXPECT_EQ(snap.accepted, 0u);
  EXPECT_NE(std::string(snap.last_reject).find("\"head\" is not tracked"), std::string::npos) << snap.last_reject;
}

TEST(Client, ObservesEveryInOrderFrameTrackedOrNot) {
  for (const bool tracked : {true, false}) {
    // What the callback touches is declared before the client, so that it outlives the receive thread, which runs
    // until ~Client joins it (declared after, ASan saw the callback push onto a vector already out of scope).
    std::mutex m;
    std::vector<FrameEvent> seen;
    ServerThread s(local_server(Version{4, 1}), tracked);
    ClientOptions o;
    o.command_port = s.server.command_port();
    Client c(o);
    c.observe_frames([&](const FrameEvent& e) {
      std::lock_guard<std::mutex> lock(m);
      seen.push_back(e);
    });
    std::string why;
    ASSERT_TRUE(c.connect(2.0, nullptr, why)) << why;
    poll_until(2.0, [&] {
      std::lock_guard<std::mutex> lock(m);
      return seen.size() >= 20;
    });
    ClientSnapshot snap;
    c.snapshot(snap);
    std::lock_guard<std::mutex> lock(m);
    ASSERT_GE(seen.size(), 20u);
    for (std::size_t k = 0; k < seen.size(); ++k) {
      const FrameEvent& e = seen[k];
      EXPECT_EQ(e.tracked[0], tracked);
      EXPECT_EQ(e.tracked[1], tracked);
      EXPECT_NEAR(e.latency, 0.002, 1e-6);
      EXPECT_FLOAT_EQ(e.body[0].position[0], 0.001f * static_cast<float>(e.frame));
      if (k > 0) {
        EXPECT_GT(e.frame, seen[k - 1].frame);
        EXPECT_GE(e.arrival, seen[k - 1].arrival);
      }
    }
    // Every frame the snapshot counted was observed, but for one whose callback may still wait for this lock (the
    // callback runs after the counters, on the receive thread).
    EXPECT_GE(seen.size() + 1, (tracked ? snap.accepted : snap.untracked));
  }
}

}  // namespace
