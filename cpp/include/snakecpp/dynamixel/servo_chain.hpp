#pragma once
/// \file dynamixel/servo_chain.hpp
/// A chain of VirtualServos on one bus: takes decoded instruction packets and produces the status packets
/// the servos would send, in order and with their return delays — the protocol half of the emulator,
/// independent of any pty or thread (Emulator in emulator.hpp adds those).
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     ServoChain chain({1, 2, 3}, /*baud=*/1000000);
///     Packet p;  ...                                  // an instruction packet from Parser
///     std::vector<Reply> replies;
///     chain.handle(p, /*now=*/0.0, /*client_baud=*/1000000, replies);
///     for (const Reply& r : replies) { /* r.bytes after r.delay_s seconds */ }
///
/// Answers, as on the real bus (e-Manual, Protocol 2.0):
///  - Ping is always answered (whatever the Status Return Level); broadcast Ping by every servo in ID order.
///  - Status Return Level 0: only Ping; 1: Ping and the read instructions; 2: everything unicast.
///  - Instructions to the broadcast ID get no status packet, except Ping, (Fast) Sync Read, (Fast) Bulk Read.
///  - (Fast) Sync/Bulk Read replies come in the order of the request's ID list; a servo that does not answer
///    ends a fast reply there (the chain of partial packets is broken), so the packet stays incomplete.
///  - A servo whose Baud Rate does not match the client's speed does not answer (it sees garbage).
///  - Return Delay Time is added before each servo's reply (cumulative along a group reply).
///  - After Reboot a servo answers the Reboot's status packet at once, then hears nothing for `reboot_time`
///    seconds while it boots (set_reboot_time; an XC330 is silent for about 0.4 s: ROBOTIS-GIT/emanual issue 1698).
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/dynamixel/crc.hpp"
#include "snakecpp/dynamixel/instructions.hpp"
#include "snakecpp/dynamixel/packet.hpp"
#include "snakecpp/dynamixel/virtual_servo.hpp"

namespace snakecpp::dynamixel {

/// A status packet to send.
struct Reply {
  double delay_s = 0;              ///< seconds after the instruction (return delays, wire time of earlier replies)
  std::uint8_t id = 0;             ///< the servo that sends it (the first servo of a fast reply)
  std::vector<std::uint8_t> bytes; ///< the packet as on the wire
};

/// The servos of one bus.
class ServoChain {
 public:
  /// Servos with the given IDs (1..252, distinct), all set to `baud` (which must be an XH430 rate).
  /// \throws std::invalid_argument naming the bad ID or rate.
  ServoChain(const std::vector<int>& ids, int baud) : baud_(baud) {
    const int bi = xh430::baud_index(baud);
    if (bi < 0)
      throw std::invalid_argument("baud = " + std::to_string(baud) +
                                  " is not an XH430 rate: need one of 9600, 57600, 115200, 1000000, 2000000, "
                                  "3000000, 4000000, 4500000");
    if (ids.empty()) throw std::invalid_argument("ids is empty: need at least one servo ID");
    for (int id : ids) {
      if (id < 0 || id > kMaxId) throw std::invalid_argument("servo id " + std::to_string(id) + " is out of range: need 0 <= id <= 252");
      for (const auto& s : servos_)
        if (s.id() == id) throw std::invalid_argument("servo id " + std::to_string(id) + " appears twice");
      servos_.emplace_back(static_cast<std::uint8_t>(id), bi);
      absent_.push_back(false);
      booting_until_.push_back(-1.0);
    }
  }

  /// Number of servos.
  std::size_t size() const { return servos_.size(); }
  /// Servo by position in the chain.
  VirtualServo& at(std::size_t i) { return servos_.at(i); }
  /// Servo by position in the chain.
  const VirtualServo& at(std::size_t i) const { return servos_.at(i); }
  /// Position of the servo with ID `id`, or -1.
  int index_of(int id) const {
    for (std::size_t i = 0; i < servos_.size(); ++i)
      if (servos_[i].id() == id) return static_cast<int>(i);
    return -1;
  }
  /// Servo by ID. \throws std::invalid_argument if there is none.
  VirtualServo& by_id(int id) {
    const int i = index_of(id);
    if (i < 0) throw std::invalid_argument("no emulated servo with id " + std::to_string(id));
    return servos_[static_cast<std::size_t>(i)];
  }
  /// Makes servo `i` disappear from the bus (true) or come back (false).
  void set_absent(std::size_t i, bool absent) { absent_.at(i) = absent; }
  /// Whether servo `i` is absent.
  bool absent(std::size_t i) const { return absent_.at(i); }
  /// The bus rate the servos were created with.
  int baud() const { return baud_; }
  /// How long a rebooted servo stays deaf [s] (0: it answers at once). \throws std::invalid_argument outside [0, 10].
  void set_reboot_time(double seconds) {
    if (!(seconds >= 0 && seconds <= 10))
      throw std::invalid_argument("reboot_time = " + std::to_string(seconds) + " s is out of range: need 0 <= reboot_time <= 10");
    reboot_time_ = seconds;
  }
  /// Whether servo `i` is booting at time `now` (after a Reboot).
  bool booting(std::size_t i, double now) const { return now < booting_until_.at(i); }

  /// Advances every servo by `dt` to time `now`.
  void step(double dt, double now) {
    for (auto& s : servos_) s.step(dt, now);
  }

  /// Processes one instruction packet received at time `now` from a client at `client_baud` bit/s (0 =
  /// unknown, every servo listens) and appends the replies.
  void handle(const Packet& p, double now, int client_baud, std::vector<Reply>& out) {
    client_baud_ = client_baud;
    now_ = now;
    if (p.is_status()) return;  // another device's status packet: servos ignore it
    const auto inst = static_cast<Instruction>(p.instruction);
    const std::uint8_t* q = p.params.data();
    const std::size_t n = p.params.size();
    double t = 0;  // running delay along a group reply
    const bool bcast = p.id == kBroadcastId;
    switch (inst) {
      case Instruction::kPing: {
        std::vector<std::size_t> order;
        for (std::size_t i = 0; i < servos_.size(); ++i)
          if (listens(i) && (bcast || servos_[i].id() == p.id)) order.push_back(i);
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return servos_[a].id() < servos_[b].id(); });
        for (std::size_t i : order) {
          auto& s = servos_[i];
          s.feed_watchdog(now);
          std::uint8_t d[3];
          s.read(0, 2, d);
          s.read(xh430::kFirmwareVersion, 1, d + 2);
          status(out, s, ErrorCode::kNone, d, 3, t);
        }
        return;
      }
      case Instruction::kRead: {
        VirtualServo* s = unicast(p.id, now);
        if (!s) return;
        if (n != 4) return reply_if(out, *s, 1, ErrorCode::kDataLength, nullptr, 0, t);
        const std::uint16_t addr = static_cast<std::uint16_t>(get_le(q, 2)), len = static_cast<std::uint16_t>(get_le(q + 2, 2));
        std::vector<std::uint8_t> d(len);
        const ErrorCode e = s->read(addr, len, d.data());
        return reply_if(out, *s, 1, e, e == ErrorCode::kNone ? d.data() : nullptr, e == ErrorCode::kNone ? len : 0, t);
      }
      case Instruction::kWrite:
      case Instruction::kRegWrite: {
        const bool reg = inst == Instruction::kRegWrite;
        for_each_target(p.id, now, [&](VirtualServo& s) {
          ErrorCode e = ErrorCode::kDataLength;
          const int level = s.status_return_level();  // the level in force when the packet arrived
          if (n >= 3) {
            const auto addr = static_cast<std::uint16_t>(get_le(q, 2));
            const auto len = static_cast<std::uint16_t>(n - 2);
            e = reg ? s.reg_write(addr, q + 2, len) : s.write(addr, q + 2, len, now);
          }
          if (!bcast && level >= 2) status(out, s, e, nullptr, 0, t);
        });
        return;
      }
      case Instruction::kAction:
        for_each_target(p.id, now, [&](VirtualServo& s) {
          const ErrorCode e = s.action(now);
          if (!bcast) reply_if(out, s, 2, e, nullptr, 0, t);
        });
        return;
      case Instruction::kReboot:
        for_each_target(p.id, now, [&](VirtualServo& s) {
          if (!bcast) reply_if(out, s, 2, ErrorCode::kNone, nullptr, 0, t);
          s.reboot();
          booting_until_[static_cast<std::size_t>(&s - servos_.data())] = now + reboot_time_;
        });
        return;
      case Instruction::kFactoryReset:
        if (bcast && n >= 1 && q[0] == 0xFF) return;  // e-Manual: ignored for broadcast + reset all
        for_each_target(p.id, now, [&](VirtualServo& s) {
          const ErrorCode e = n == 1 ? s.factory_reset(q[0]) : ErrorCode::kDataLength;
          if (!bcast) reply_if(out, s, 2, e, nullptr, 0, t);
        });
        return;
      case Instruction::kClear:
        for_each_target(p.id, now, [&](VirtualServo& s) {
          const bool ok = n == 5 && q[0] == 0x01 && q[1] == 0x44 && q[2] == 0x58 && q[3] == 0x4C && q[4] == 0x22;
          const ErrorCode e = ok ? s.clear_multi_turn() : ErrorCode::kDataRange;
          if (!bcast) reply_if(out, s, 2, e, nullptr, 0, t);
        });
        return;
      case Instruction::kSyncWrite: {
        if (!bcast || n < 4) return;
        const auto addr = static_cast<std::uint16_t>(get_le(q, 2)), len = static_cast<std::uint16_t>(get_le(q + 2, 2));
        if (len == 0) return;
        for (std::size_t off = 4; off + 1 + len <= n; off += 1u + len) {
          const int i = index_of(q[off]);
          if (i < 0 || !listens(static_cast<std::size_t>(i))) continue;
          auto& s = servos_[static_cast<std::size_t>(i)];
          s.feed_watchdog(now);
          s.write(addr, q + off + 1, len, now);
        }
        // every listening servo saw a broadcast instruction
        feed_all(now);
        return;
      }
      case Instruction::kBulkWrite: {
        if (!bcast) return;
        for (std::size_t off = 0; off + 5 <= n;) {
          const auto len = static_cast<std::uint16_t>(get_le(q + off + 3, 2));
          if (off + 5 + len > n) break;
          const int i = index_of(q[off]);
          if (i >= 0 && listens(static_cast<std::size_t>(i)))
            servos_[static_cast<std::size_t>(i)].write(static_cast<std::uint16_t>(get_le(q + off + 1, 2)), q + off + 5, len, now);
          off += 5u + len;
        }
        feed_all(now);
        return;
      }
      case Instruction::kSyncRead:
      case Instruction::kFastSyncRead: {
        if (!bcast || n < 5) return;
        const auto addr = static_cast<std::uint16_t>(get_le(q, 2)), len = static_cast<std::uint16_t>(get_le(q + 2, 2));
        std::vector<GroupItem> items;
        for (std::size_t k = 4; k < n; ++k) items.push_back({q[k], addr, len});
        group_read(items, inst == Instruction::kFastSyncRead, now, out);
        return;
      }
      case Instruction::kBulkRead:
      case Instruction::kFastBulkRead: {
        if (!bcast) return;
        std::vector<GroupItem> items;
        for (std::size_t off = 0; off + 5 <= n; off += 5)
          items.push_back({q[off], static_cast<std::uint16_t>(get_le(q + off + 1, 2)), static_cast<std::uint16_t>(get_le(q + off + 3, 2))});
        group_read(items, inst == Instruction::kFastBulkRead, now, out);
        return;
      }
      default: {
        VirtualServo* s = unicast(p.id, now);
        if (s) reply_if(out, *s, 2, ErrorCode::kInstruction, nullptr, 0, t);
        return;
      }
    }
  }

 private:
  /// One servo's part of a group read.
  struct GroupItem {
    std::uint8_t id;        ///< servo
    std::uint16_t address;  ///< first address
    std::uint16_t length;   ///< bytes
  };

  /// Whether servo `i` is on the bus and understands the client's speed.
  bool listens(std::size_t i) const {
    if (absent_[i] || now_ < booting_until_[i]) return false;
    if (client_baud_ <= 0) return true;
    const int rate = xh430::kBaudRates[static_cast<std::size_t>(servos_[i].baud_index())];
    return std::abs(rate - client_baud_) <= rate / 50;  // 2 %: what a UART tolerates
  }
  /// The listening servo addressed by a unicast `id`, fed; nullptr if none. Searched among the listening servos:
  /// after a write of ID, two servos may share an ID at two rates, and only the one at the client's rate hears.
  VirtualServo* unicast(std::uint8_t id, double now) {
    if (id == kBroadcastId) return nullptr;
    for (std::size_t i = 0; i < servos_.size(); ++i)
      if (servos_[i].id() == id && listens(i)) {
        servos_[i].feed_watchdog(now);
        return &servos_[i];
      }
    return nullptr;
  }
  /// Calls f on the servo `id`, or on every listening servo for the broadcast ID.
  template <typename F>
  void for_each_target(std::uint8_t id, double now, F f) {
    if (id != kBroadcastId) {
      if (VirtualServo* s = unicast(id, now)) f(*s);
      return;
    }
    for (std::size_t i = 0; i < servos_.size(); ++i)
      if (listens(i)) {
        servos_[i].feed_watchdog(now);
        f(servos_[i]);
      }
  }
  /// Feeds the watchdog of every listening servo.
  void feed_all(double now) {
    for (std::size_t i = 0; i < servos_.size(); ++i)
      if (listens(i)) servos_[i].feed_watchdog(now);
  }
  /// Wire time of `bytes` at the client's rate (the servos that answer run at it), else at the bus rate.
  double wire(std::size_t bytes) const { return static_cast<double>(bytes) * 10.0 / (client_baud_ > 0 ? client_baud_ : baud_); }
  /// Appends a status packet of `s` after its return delay, advancing the running delay `t`.
  void status(std::vector<Reply>& out, const VirtualServo& s, ErrorCode e, const std::uint8_t* d, std::size_t n, double& t) {
    Reply r;
    r.id = s.id();
    encode_status(r.bytes, s.id(), s.error_byte(e), d, n);
    t += s.return_delay_s();
    r.delay_s = t;
    t += wire(r.bytes.size());
    out.push_back(std::move(r));
  }
  /// status() if the servo's Status Return Level is at least `level`.
  void reply_if(std::vector<Reply>& out, const VirtualServo& s, int level, ErrorCode e, const std::uint8_t* d,
                std::size_t n, double& t) {
    if (s.status_return_level() >= level) status(out, s, e, d, n, t);
  }

  /// (Fast) Sync / Bulk Read replies.
  void group_read(const std::vector<GroupItem>& items, bool fast, double now, std::vector<Reply>& out) {
    feed_all(now);
    double t = 0;
    if (!fast) {
      for (const GroupItem& g : items) {
        const int i = index_of(g.id);
        if (i < 0 || !listens(static_cast<std::size_t>(i))) continue;  // a missing servo: silence, the rest answer
        auto& s = servos_[static_cast<std::size_t>(i)];
        std::vector<std::uint8_t> d(g.length);
        const ErrorCode e = s.read(g.address, g.length, d.data());
        reply_if(out, s, 1, e, e == ErrorCode::kNone ? d.data() : nullptr, e == ErrorCode::kNone ? g.length : 0, t);
      }
      return;
    }
    // Fast: one packet; each servo appends error, id, data and the CRC of everything so far. The length
    // field counts all servos of the request, so a break in the chain leaves the packet incomplete.
    std::size_t length = 1;  // instruction
    for (const GroupItem& g : items) length += g.length + 4u;
    Reply r;
    r.bytes = {kHeader0, kHeader1, kHeader2, kReserved, kBroadcastId, static_cast<std::uint8_t>(length & 0xFF),
               static_cast<std::uint8_t>(length >> 8), static_cast<std::uint8_t>(Instruction::kStatus)};
    bool first = true;
    for (const GroupItem& g : items) {
      const int i = index_of(g.id);
      if (i < 0 || !listens(static_cast<std::size_t>(i))) break;
      auto& s = servos_[static_cast<std::size_t>(i)];
      if (s.status_return_level() < 1) break;
      if (first) r.id = s.id();
      first = false;
      std::vector<std::uint8_t> d(g.length, 0);
      const ErrorCode e = s.read(g.address, g.length, d.data());
      r.bytes.push_back(s.error_byte(e));
      r.bytes.push_back(s.id());
      r.bytes.insert(r.bytes.end(), d.begin(), d.end());
      const std::uint16_t crc = crc16(r.bytes.data(), r.bytes.size());
      r.bytes.push_back(static_cast<std::uint8_t>(crc & 0xFF));
      r.bytes.push_back(static_cast<std::uint8_t>(crc >> 8));
      t += s.return_delay_s();
    }
    if (first) return;
    r.delay_s = t;
    out.push_back(std::move(r));
  }

  std::vector<VirtualServo> servos_;  ///< the chain
  std::vector<bool> absent_;          ///< servos taken off the bus
  std::vector<double> booting_until_; ///< a rebooted servo hears nothing before this time [s]
  double reboot_time_ = 0.4;          ///< how long a Reboot keeps a servo deaf [s]
  double now_ = 0;                    ///< time of the current handle() [s]
  int baud_;                          ///< bus rate
  int client_baud_ = 0;               ///< speed of the client during the current handle()
};

}  // namespace snakecpp::dynamixel
