// The UDP head pose source: the SNKP datagram checks, and the source on a real localhost socket (newest pose,
// out-of-order and malformed datagrams counted and never used, arrival stamps on the loop clock).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "snakecpp/mocap/udp_pose.hpp"

using namespace snakecpp;
using namespace snakecpp::firmware;
using namespace snakecpp::mocap;

namespace {

std::vector<std::uint8_t> yaw_datagram(std::uint32_t frame, double t, double x, double y, double theta) {
  std::vector<std::uint8_t> b(snkp::kYawSize);
  snkp::encode_yaw(b.data(), frame, t, x, y, theta);
  return b;
}

std::vector<std::uint8_t> quat_datagram(std::uint32_t frame, double t, double x, double y, double qx, double qy,
                                        double qz, double qw) {
  std::vector<std::uint8_t> b = yaw_datagram(frame, t, x, y, 0);
  b[5] = 1;
  b.resize(snkp::kQuatSize);
  snkp::put_f64(b.data() + 40, qx);
  snkp::put_f64(b.data() + 48, qy);
  snkp::put_f64(b.data() + 56, qz);
  snkp::put_f64(b.data() + 64, qw);
  return b;
}

snkp::Reject check(const std::vector<std::uint8_t>& b) {
  snkp::Datagram d;
  return snkp::decode(b.data(), b.size(), d);
}

/// A sender on localhost.
struct Sender {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  explicit Sender(int port) {
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~Sender() { ::close(fd); }
  void send(const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(b.size()));
  }
};

/// Waits until `pred()` or 2 s.
template <typename P>
bool eventually(P pred) {
  for (int i = 0; i < 400; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

mocap::MocapConfig udp_config(int port) {
  mocap::MocapConfig m;
  m.source = "udp";
  m.udp_address = "127.0.0.1";
  m.udp_port = port;
  return m;
}

}  // namespace

TEST(SnkpDatagram, DecodesYawAndQuaternion) {
  snkp::Datagram d;
  auto b = yaw_datagram(7, 1.25, 0.5, -0.25, 0.3);
  ASSERT_EQ(snkp::decode(b.data(), b.size(), d), snkp::Reject::kNone);
  EXPECT_EQ(d.frame, 7u);
  EXPECT_EQ(d.capture, 1.25);
  EXPECT_EQ(d.x, 0.5);
  EXPECT_EQ(d.y, -0.25);
  EXPECT_EQ(d.theta, 0.3);
  // A rotation of 0.7 rad about z, then a small tilt about x: the yaw is still 0.7.
  const double h = 0.35, tilt = 0.05;
  // q = q_z(0.7) * q_x(0.1)
  const double qw = std::cos(h) * std::cos(tilt), qx = std::cos(h) * std::sin(tilt), qy = std::sin(h) * std::sin(tilt),
               qz = std::sin(h) * std::cos(tilt);
  b = quat_datagram(8, 1.3, 0.1, 0.2, qx, qy, qz, qw);
  ASSERT_EQ(snkp::decode(b.data(), b.size(), d), snkp::Reject::kNone);
  EXPECT_NEAR(d.theta, 0.7, 1e-12);
}

TEST(SnkpDatagram, RejectsEveryMalformedKind) {
  auto good = yaw_datagram(1, 0, 0, 0, 0);
  EXPECT_EQ(check(good), snkp::Reject::kNone);
  auto b = good;
  b.pop_back();
  EXPECT_EQ(check(b), snkp::Reject::kLength);
  b = good;
  b.push_back(0);
  EXPECT_EQ(check(b), snkp::Reject::kLength);
  EXPECT_EQ(check({0x53, 0x4E}), snkp::Reject::kLength);
  b = good;
  b[0] = 'X';
  EXPECT_EQ(check(b), snkp::Reject::kHeader);
  b = good;
  b[4] = 2;  // version
  EXPECT_EQ(check(b), snkp::Reject::kHeader);
  b = good;
  b[5] = 9;  // kind
  EXPECT_EQ(check(b), snkp::Reject::kHeader);
  b = good;
  b[13] = 1;  // reserved
  EXPECT_EQ(check(b), snkp::Reject::kHeader);
  b = good;
  b[5] = 1;  // a quaternion kind of yaw length
  EXPECT_EQ(check(b), snkp::Reject::kLength);
  EXPECT_EQ(check(yaw_datagram(1, 0, std::nan(""), 0, 0)), snkp::Reject::kNotFinite);
  EXPECT_EQ(check(yaw_datagram(1, 0, 0, 0, INFINITY)), snkp::Reject::kNotFinite);
  EXPECT_EQ(check(yaw_datagram(1, std::nan(""), 0, 0, 0)), snkp::Reject::kNotFinite);
  EXPECT_EQ(check(yaw_datagram(1, 0, 1001, 0, 0)), snkp::Reject::kRange);
  EXPECT_EQ(check(quat_datagram(1, 0, 0, 0, 0, 0, 0, 1.02)), snkp::Reject::kRange);  // not a unit quaternion
  EXPECT_EQ(check(quat_datagram(1, 0, 0, 0, 0, 0, 0, 1.005)), snkp::Reject::kNone);
}

TEST(UdpPoseSource, KeepsTheNewestValidPoseAndCountsRejections) {
  UdpPoseSource src(udp_config(0 + 39871));
  ASSERT_EQ(src.port(), 39871);
  EXPECT_FALSE(src.wait_ready(0.05, nullptr));  // nothing sent yet
  Sender tx(src.port());
  tx.send(yaw_datagram(10, 5.0, 1.0, 2.0, 0.5));
  ASSERT_TRUE(src.wait_ready(2.0, nullptr));
  const double loop_now = 0.0;
  src.start(VectorN<double>::Zero(3), loop_now);
  EXPECT_TRUE(src.latest().valid);
  EXPECT_EQ(src.latest().head, Vector3<double>(1.0, 2.0, 0.5));
  EXPECT_LE(src.latest().stamp, loop_now);  // arrived before the loop's t = 0
  EXPECT_GT(src.latest().stamp, -1.0);
  // Out of order: an older frame, the same frame again, a newer frame with an older capture time.
  tx.send(yaw_datagram(9, 4.9, 9.0, 9.0, 9.0));
  tx.send(yaw_datagram(10, 5.0, 9.0, 9.0, 9.0));
  tx.send(yaw_datagram(11, 4.0, 9.0, 9.0, 9.0));
  // Malformed: truncated, bad magic, NaN.
  auto cut = yaw_datagram(12, 5.1, 9, 9, 9);
  cut.resize(20);
  tx.send(cut);
  auto magic = yaw_datagram(12, 5.1, 9, 9, 9);
  magic[1] = 0;
  tx.send(magic);
  tx.send(yaw_datagram(12, 5.1, std::nan(""), 9, 9));
  tx.send(yaw_datagram(12, 5.1, 1.5, 2.5, -0.5));  // the only good one
  ASSERT_TRUE(eventually([&] { return src.stats().received == 8; }));
  const UdpPoseStats st = src.stats();
  EXPECT_EQ(st.accepted, 2u);
  EXPECT_EQ(st.out_of_order, 3u);
  EXPECT_EQ(st.malformed, 3u);
  EXPECT_EQ(st.last_frame, 12u);
  EXPECT_EQ(src.rejected(), 6u);
  src.observe_joints(VectorN<double>::Zero(3), 0.5);
  EXPECT_EQ(src.latest().head, Vector3<double>(1.5, 2.5, -0.5));
  // The last rejection is named (here the NaN one).
  EXPECT_NE(std::string(src.last_reject()).find("not_finite"), std::string::npos) << src.last_reject();
  // Age: stamps are arrival times on the loop clock (loop time 0 = the start() call).
  const double age = 0.5 - src.latest().stamp;
  EXPECT_GT(age, 0.4);  // it arrived just after start, and we pretend the loop is at 0.5 s
  EXPECT_LT(age, 0.6);
}

TEST(UdpPoseSource, BadAddressOrBusyPortIsAClearError) {
  mocap::MocapConfig m = udp_config(39872);
  m.udp_address = "localhost";  // not a numeric IPv4 address
  try {
    UdpPoseSource s(m);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("[mocap] udp_address = \"localhost\""), std::string::npos) << e.what();
  }
  UdpPoseSource first(udp_config(39873));
  try {
    UdpPoseSource second(udp_config(39873));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:39873"), std::string::npos) << e.what();
  }
}
