#pragma once
/// \file natnet/stream_server.hpp
/// The server side of NatNet as Motive presents it to a client: the command port answers connect, keep-alive and
/// model-definition requests; frames go to every client that connected (unicast) or to the multicast group.
/// `snake-natnet-serve` (cpp/apps/snake_natnet_serve.cpp) drives it from a recorded take.
///
/// Tutorial
/// --------
///     StreamServerOptions o;                      // 127.0.0.1, ports 1510 / 1511, unicast, NatNet 4.1
///     o.bodies = {{"head", 1}, {"tail", 2}};
///     StreamServer server(o);                     // binds; throws std::runtime_error naming address and port
///     server.command_port();                      // the bound port (0 in the options: any free one)
///     server.serve_commands(0.002);               // answers requests for up to 2 ms
///     server.send_frame(frame);                   // to the subscribers, or the group
///
/// Unicast as Motive does it: a client sends kConnect from its command socket; the server replies with the server
/// info to that address and from then on sends frames there too, for as long as the client keeps sending
/// (kKeepAlive or any request) at least every `subscriber_timeout` seconds. Multicast: frames go from the data
/// socket to `multicast_group:data_port`; requests are still answered by unicast to their sender. The playback
/// requests "TimelinePlay" and "TimelineStop" set `playing()`, as they start and stop a take in Motive.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "snakecpp/firmware/loop_clock.hpp"
#include "snakecpp/mocap/motive_frame.hpp"
#include "snakecpp/natnet/frame_of_data.hpp"
#include "snakecpp/natnet/message.hpp"
#include "snakecpp/natnet/model_definitions.hpp"
#include "snakecpp/natnet/server_info.hpp"

namespace snakecpp::natnet {

/// How a StreamServer listens and streams.
struct StreamServerOptions {
  std::string server = "127.0.0.1";                  ///< the address it binds (and multicasts from)
  int command_port = kDefaultCommandPort;            ///< 0: any free port
  int data_port = kDefaultDataPort;                  ///< multicast destination port
  bool multicast = false;
  std::string multicast_group = kDefaultMulticastGroup;
  Version version{4, 1};                             ///< the NatNet version of its messages
  std::vector<RigidBodyName> bodies;                 ///< what the model definitions describe
  double subscriber_timeout = 10.0;                  ///< a unicast client silent this long gets no more frames [s]
  std::uint64_t clock_frequency = 10000000;          ///< ticks per second of the frame stamps (a 10 MHz clock)
  std::string application = "snakecpp natnet-serve"; ///< the server info's application name (Motive says "Motive")
};

/// Counters of a StreamServer.
struct StreamServerStats {
  std::size_t requests = 0;        ///< messages received on the command port
  std::size_t connects = 0;
  std::size_t model_requests = 0;
  std::size_t unrecognized = 0;    ///< requests answered with kUnrecognizedRequest
  std::size_t frames_sent = 0;     ///< frames sent (to each subscriber, or once to the group)
  std::size_t plays = 0;           ///< "TimelinePlay" requests that started the take
};

/// A rigid body `id` at floor pose `p`, `height` above the floor and level, in Motive's frame for `up_axis`; an
/// untracked body (`valid` false) streams zeros with the tracking flag off, as Motive sends an occluded one.
inline RigidBodyPose floor_rigid_body(std::int32_t id, const mocap::FloorPose& p, bool valid, double height,
                                      std::string_view up_axis = "y") {
  RigidBodyPose b;
  b.id = id;
  b.tracking_valid = valid;
  if (!valid) return b;
  const mocap::MotivePose m = mocap::motive_pose(p, height, up_axis);
  for (int k = 0; k < 3; ++k) b.position[k] = static_cast<float>(m.position[k]);
  for (int k = 0; k < 4; ++k) b.orientation[k] = static_cast<float>(m.orientation[k]);
  return b;
}

/// Stamps `f` as captured (camera mid-exposure) at `capture` seconds of the monotonic clock, in a stream that
/// started at `t0`: the frame's timestamp, its mid-exposure stamp in ticks of `clock_frequency`, and the 4.1
/// precision timestamp.
inline void stamp_capture(FrameOfData& f, double capture, double t0, std::uint64_t clock_frequency) {
  f.timestamp = capture - t0;
  f.stamp_mid_exposure = static_cast<std::uint64_t>(capture * static_cast<double>(clock_frequency));
  const double whole = std::floor(capture);
  f.precision_seconds = static_cast<std::uint32_t>(whole);
  f.precision_fraction = static_cast<std::uint32_t>((capture - whole) * 4294967296.0);
}

/// See the file comment.
class StreamServer {
 public:
  explicit StreamServer(const StreamServerOptions& o) : o_(o) {
    if (!supported(o.version)) throw std::runtime_error("natnet-serve: --version must be 3.0 or later");
    if (inet_pton(AF_INET, o.server.c_str(), &server_addr_) != 1)
      throw std::runtime_error("natnet-serve: --server \"" + o.server + "\" is not an IPv4 address");
    command_fd_ = bind_udp(o.server, o.command_port, "--command-port");
    command_port_ = local_port(command_fd_);
    if (inet_pton(AF_INET, o.multicast_group.c_str(), &group_) != 1)
      throw std::runtime_error("natnet-serve: multicast group \"" + o.multicast_group + "\" is not an IPv4 address");
    if (o.multicast) {
      data_fd_ = bind_udp(o.server, 0, "data socket");
      const unsigned char ttl = 1, loop = 1;
      ::setsockopt(data_fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
      ::setsockopt(data_fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
      if (::setsockopt(data_fd_, IPPROTO_IP, IP_MULTICAST_IF, &server_addr_, sizeof server_addr_) != 0)
        throw std::runtime_error("natnet-serve: cannot multicast from " + o.server + ": " + std::strerror(errno));
    }
    info_.application = o.application;
    info_.natnet = o.version;
    info_.clock_frequency = o.clock_frequency;
    info_.data_port = static_cast<std::uint16_t>(o.data_port);
    info_.multicast = o.multicast;
    std::memcpy(info_.multicast_group, &group_, 4);
  }
  StreamServer(const StreamServer&) = delete;
  StreamServer& operator=(const StreamServer&) = delete;
  ~StreamServer() {
    if (command_fd_ >= 0) ::close(command_fd_);
    if (data_fd_ >= 0) ::close(data_fd_);
  }

  int command_port() const { return command_port_; }
  const StreamServerOptions& options() const { return o_; }
  const StreamServerStats& stats() const { return stats_; }
  /// Whether a client asked for the take to play ("TimelinePlay", until a "TimelineStop").
  bool playing() const { return playing_; }
  /// Unicast clients that will get the next frame.
  int subscribers() const {
    const double now = firmware::monotonic_now();
    int n = 0;
    for (const auto& s : subscribers_) n += now - s.last_seen <= o_.subscriber_timeout ? 1 : 0;
    return n;
  }
  /// Ticks of the server clock now (the frame stamps' unit).
  std::uint64_t ticks_now() const {
    return static_cast<std::uint64_t>(firmware::monotonic_now() * static_cast<double>(o_.clock_frequency));
  }

  /// Answers the requests that arrive within `seconds` (0: only those already queued).
  void serve_commands(double seconds) {
    const double t_end = firmware::monotonic_now() + seconds;
    for (;;) {
      const double left = t_end - firmware::monotonic_now();
      pollfd p{command_fd_, POLLIN, 0};
      const int ms = left > 0 ? static_cast<int>(left * 1000) : 0;
      if (::poll(&p, 1, ms) <= 0) {
        if (firmware::monotonic_now() >= t_end) return;
        continue;
      }
      sockaddr_in from{};
      socklen_t fl = sizeof from;
      const ssize_t r = ::recvfrom(command_fd_, buf_, sizeof buf_, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &fl);
      if (r > 0) handle(static_cast<std::size_t>(r), from);
      if (left <= 0) return;
    }
  }

  /// Sends a frame to every live subscriber (unicast) or to the group (multicast).
  void send_frame(const FrameOfData& f) {
    write_frame_of_data(out_, f, o_.version);
    send_frame_bytes(out_.data(), out_.size());
  }
  /// Stamps `f` as sent now (received = its mid-exposure stamp, transmit = now) and sends it: what Motive's
  /// stamps say of a frame it streams as soon as it has solved it.
  void transmit(FrameOfData& f) {
    f.stamp_received = f.stamp_mid_exposure;
    f.stamp_transmit = ticks_now();
    send_frame(f);
  }
  /// Sends raw bytes as a frame would go (the emulator's malformed-packet fault).
  void send_frame_bytes(const std::uint8_t* data, std::size_t size) {
    if (o_.multicast) {
      sockaddr_in to{};
      to.sin_family = AF_INET;
      to.sin_addr = group_;
      to.sin_port = htons(static_cast<std::uint16_t>(o_.data_port));
      if (::sendto(data_fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) > 0) ++stats_.frames_sent;
      return;
    }
    const double now = firmware::monotonic_now();
    for (const auto& s : subscribers_)
      if (now - s.last_seen <= o_.subscriber_timeout &&
          ::sendto(command_fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&s.addr), sizeof s.addr) > 0)
        ++stats_.frames_sent;
  }

 private:
  struct Subscriber {
    sockaddr_in addr{};
    double last_seen = 0;
  };

  static int bind_udp(const std::string& address, int port, const char* what) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error(std::string("natnet-serve: socket: ") + std::strerror(errno));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, address.c_str(), &a.sin_addr);
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      ::close(fd);
      throw std::runtime_error(std::string("natnet-serve: cannot bind ") + what + " " + address + ":" +
                               std::to_string(port) + ": " + std::strerror(e));
    }
    return fd;
  }
  static int local_port(int fd) {
    sockaddr_in a{};
    socklen_t l = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &l);
    return ntohs(a.sin_port);
  }

  void reply(const sockaddr_in& to) {
    ::sendto(command_fd_, out_.data(), out_.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }

  void touch(const sockaddr_in& from) {
    const double now = firmware::monotonic_now();
    for (auto& s : subscribers_)
      if (s.addr.sin_addr.s_addr == from.sin_addr.s_addr && s.addr.sin_port == from.sin_port) {
        s.last_seen = now;
        return;
      }
    subscribers_.push_back({from, now});
  }

  void handle(std::size_t len, const sockaddr_in& from) {
    MessageHeader h;
    ++stats_.requests;
    // Requests are read leniently: clients differ in what follows the header (a connect is 0 to 273 bytes, and
    // some clients count a trailing NUL, some do not), and only the message id matters here.
    read_header(buf_, len, h);
    if (len < kHeaderSize) return;  // not a NatNet request: ignored, as a server would
    switch (h.id) {
      case MessageId::kConnect:
        ++stats_.connects;
        write_server_info(out_, info_);
        reply(from);
        if (!o_.multicast) touch(from);
        return;
      case MessageId::kKeepAlive:
        if (!o_.multicast) touch(from);
        return;
      case MessageId::kRequestModelDef:
        ++stats_.model_requests;
        write_model_definitions(out_, o_.bodies, o_.version);
        reply(from);
        if (!o_.multicast) touch(from);
        return;
      case MessageId::kDisconnect:
        for (auto it = subscribers_.begin(); it != subscribers_.end(); ++it)
          if (it->addr.sin_addr.s_addr == from.sin_addr.s_addr && it->addr.sin_port == from.sin_port) {
            subscribers_.erase(it);
            break;
          }
        return;
      case MessageId::kRequest: {
        // Motive's playback commands ("TimelinePlay", "TimelineStop"): a client can start a recorded take in step
        // with itself. Answered with a kResponse holding the int32 result 0 (success).
        const std::size_t n = len - kHeaderSize;
        const char* text = reinterpret_cast<const char*>(buf_ + kHeaderSize);
        const std::string command(text, ::strnlen(text, n));
        if (command == "TimelinePlay" || command == "TimelineStop") {
          if (command == "TimelinePlay" && !playing_) ++stats_.plays;
          playing_ = command == "TimelinePlay";
          begin_message(out_, MessageId::kResponse);
          ByteWriter(out_).i32(0);
          finish_message(out_);
          reply(from);
          if (!o_.multicast) touch(from);
          return;
        }
        [[fallthrough]];
      }
      default:
        ++stats_.unrecognized;
        begin_message(out_, MessageId::kUnrecognizedRequest);
        finish_message(out_);
        reply(from);
        return;
    }
  }

  StreamServerOptions o_;
  ServerInfo info_;
  in_addr server_addr_{};
  in_addr group_{};
  int command_fd_ = -1;
  int data_fd_ = -1;
  int command_port_ = 0;
  std::vector<Subscriber> subscribers_;
  std::uint8_t buf_[kMaxPacketSize];
  std::vector<std::uint8_t> out_;
  StreamServerStats stats_;
  bool playing_ = false;
};

}  // namespace snakecpp::natnet
