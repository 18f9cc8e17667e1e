#pragma once
/// \file replies.hpp
/// The shapes of the replies the driver waits for, one class per kind of reply: what the deadline is
/// computed from, which packets belong to the reply, where their data go, and what is reported when the
/// reply is incomplete at the deadline. ReplyWaiter (reply_waiter.hpp) runs the wait; these classes only
/// judge packets, so the rules for one instruction can be read in one place.
///
/// Tutorial (what Bus::sync_read does, in short)
/// ---------------------------------------------
///     encode_sync_read(tx_, address, length, ids, n);
///     detail::SyncReadReplies reply(address, length, ids, n, out, errors);
///     BusStatus st = waiter_.transact(tx_, reply);   // retries re-encode the request for the missing servos
///
/// The shapes differ where the protocol differs (one packet per servo, or one combined packet whose parts
/// carry their own CRCs), and in a few places where the driver has always behaved differently per
/// instruction (Bulk Read: see BulkReadReplies); those differences are kept so that outcomes and counters
/// stay what they were.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "snakecpp/dynamixel/bus_status.hpp"
#include "snakecpp/dynamixel/instructions.hpp"
#include "snakecpp/dynamixel/packet.hpp"
#include "snakecpp/dynamixel/protocol.hpp"
#include "snakecpp/dynamixel/reply_waiter.hpp"

namespace snakecpp::dynamixel::detail {

/// Room for the ID list of a group instruction (Sync Read and Fast Sync Read take at most 253 servos).
inline constexpr std::size_t kMaxGroup = 256;

/// Names in `st` the first of the `n` servos `ids` that has not answered (`got[k]` == 0), if any.
inline void name_first_missing(const std::uint8_t* got, const std::uint8_t* ids, std::size_t n, BusStatus& st) {
  for (std::size_t k = 0; k < n; ++k)
    if (!got[k]) {
      st.id = ids[k];
      return;
    }
}

/// One status packet from servo `id` with `data_len` data bytes (Ping, Read, Write, Reg Write, Action,
/// Reboot, Factory Reset), or no reply at all (`expected = false`: broadcast instructions, Sync Write,
/// Bulk Write, Status Return Level below what the instruction needs).
class StatusReply {
 public:
  static constexpr Counted kCounted = Counted::kPerCall;

  StatusReply(std::uint8_t id, std::size_t data_len, bool expected) : id_(id), data_len_(data_len), expected_(expected) {}

  BusStatus start() {
    done_ = !expected_;
    BusStatus st;
    st.id = id_;
    return st;
  }
  ReplyWindow window() const { return ReplyWindow::wire(status_bytes(data_len_) + 2, 1); }
  bool complete() const { return done_; }

  /// The servo's packet; an error number settles the attempt whatever the size (a refusing servo sends no
  /// data), while a packet of the wrong size without one is not the answer to this request.
  Take take(const Packet& p, BusStatus& st) {
    if (!p.is_status() || p.id != id_ || p.params.empty()) return Take::kStale;
    const std::uint8_t e = p.error();
    if (error_code(e) != ErrorCode::kNone) {
      st.fault = Fault::kServoError;
      st.error = e;
      done_ = true;
      return Take::kFirstError;
    }
    if (p.data_size() != data_len_) return Take::kStale;
    st.fault = Fault::kNone;
    st.error = e;  // the alert bit, if set
    done_ = true;
    return Take::kPart;
  }
  Fault expire(const Leftover& rest, BusStatus&) { return rest.fault(); }
  void retry(std::vector<std::uint8_t>&) {}  // the same request again

 private:
  std::uint8_t id_;
  std::size_t data_len_;
  bool expected_;
  bool done_ = false;
};

/// Sync Read: one status packet per servo, in any order. A retry asks only the servos that have not
/// answered yet: the others' data are already in `out`, and asking them again would only cost bus time.
class SyncReadReplies {
 public:
  static constexpr Counted kCounted = Counted::kPerCall;

  /// `n` (1..253, checked by the caller) servos `ids`; servo i's data go to out[i * length], its error byte
  /// to errors[i] (either may be null).
  SyncReadReplies(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids, std::size_t n,
                  std::uint8_t* out, std::uint8_t* errors)
      : address_(address), length_(length), todo_(n), out_(out), errors_(errors) {
    for (std::size_t i = 0; i < n; ++i) {
      ids_[i] = ids[i];
      pos_[i] = i;
    }
  }

  BusStatus start() {
    got_.fill(0);
    received_ = 0;
    BusStatus st;
    st.id = kBroadcastId;  // until a servo is named
    return st;
  }
  ReplyWindow window() const { return ReplyWindow::wire((status_bytes(length_) + 2) * todo_, todo_); }
  bool complete() const { return received_ == todo_; }

  Take take(const Packet& p, BusStatus& st) {
    std::size_t k = todo_;
    if (p.is_status() && !p.params.empty())
      for (std::size_t j = 0; j < todo_; ++j)
        if (ids_[j] == p.id && !got_[j]) k = j;
    if (k == todo_) return Take::kStale;  // not asked, or already answered
    const std::uint8_t e = p.error();
    if (error_code(e) == ErrorCode::kNone && p.data_size() != length_) return Take::kStale;
    got_[k] = 1;
    ++received_;
    if (errors_) errors_[pos_[k]] = e;
    if (error_code(e) == ErrorCode::kNone) {
      if (out_) std::copy(p.data(), p.data() + length_, out_ + pos_[k] * length_);
      if ((e & kErrorAlert) && st.ok() && !st.alert()) {  // name the first servo with an alert
        st.id = p.id;
        st.error = e;
      }
      return Take::kPart;
    }
    if (st.fault == Fault::kServoError) return Take::kPart;  // the first error is the one reported
    st.fault = Fault::kServoError;
    st.id = p.id;
    st.error = e;
    return Take::kFirstError;
  }
  Fault expire(const Leftover& rest, BusStatus& st) {
    name_first_missing(got_.data(), ids_.data(), todo_, st);
    return rest.fault();
  }
  /// Keeps only the servos that did not answer and encodes the request for them.
  void retry(std::vector<std::uint8_t>& tx) {
    std::size_t m = 0;
    for (std::size_t k = 0; k < todo_; ++k)
      if (!got_[k]) {
        ids_[m] = ids_[k];
        pos_[m] = pos_[k];
        ++m;
      }
    todo_ = m;
    encode_sync_read(tx, address_, length_, ids_.data(), todo_, false);
  }

 private:
  std::uint16_t address_, length_;
  std::size_t todo_;                         ///< servos asked in this attempt
  std::uint8_t* out_;
  std::uint8_t* errors_;
  std::array<std::uint8_t, kMaxGroup> ids_{};  ///< the servos asked in this attempt
  std::array<std::size_t, kMaxGroup> pos_{};   ///< their positions in the caller's ID list
  std::array<std::uint8_t, kMaxGroup> got_{};  ///< answered in this attempt
  std::size_t received_ = 0;
};

/// Fast Sync Read: one packet from ID 0xFE holding every servo's part (error, id, data, CRC) in request
/// order. A retry repeats the whole request: the combined reply cannot be asked for in pieces.
class FastSyncReadReply {
 public:
  static constexpr Counted kCounted = Counted::kPerCall;

  FastSyncReadReply(std::uint16_t length, const std::uint8_t* ids, std::size_t n, std::uint8_t* out,
                    std::uint8_t* errors)
      : length_(length), ids_(ids), n_(n), out_(out), errors_(errors) {
    for (std::size_t k = 0; k < n; ++k) lengths_[k] = length;
  }

  BusStatus start() {
    done_ = false;
    bad_shape_ = false;
    BusStatus st;
    st.id = ids_[0];
    return st;
  }
  ReplyWindow window() const { return ReplyWindow::wire(fast_sync_reply_bytes(n_, length_) + 2, n_); }
  bool complete() const { return done_; }

  Take take(const Packet& p, BusStatus& st) {
    if (!p.is_status() || p.id != kBroadcastId) return Take::kStale;
    if (split_fast_reply(p, lengths_.data(), n_, entries_.data()) != static_cast<int>(n_)) {
      // A first servo with an error answers with a short packet (error byte, its ID) or the full shape.
      if (p.params.size() >= 2 && error_code(p.params[0]) != ErrorCode::kNone) {
        st.fault = Fault::kServoError;
        st.id = p.params[1];
        st.error = p.params[0];
        done_ = true;
        return Take::kFirstError;
      }
      bad_shape_ = true;
      return Take::kStale;
    }
    for (std::size_t k = 0; k < n_; ++k)
      if (entries_[k].id != ids_[k]) {
        bad_shape_ = true;
        return Take::kStale;
      }
    done_ = true;
    st.fault = Fault::kNone;
    st.id = 0;
    st.error = 0;
    Take t = Take::kPart;
    for (std::size_t k = 0; k < n_; ++k) {
      const std::uint8_t e = entries_[k].error;
      if (errors_) errors_[k] = e;
      if (error_code(e) == ErrorCode::kNone) {
        if (out_) std::copy(entries_[k].data, entries_[k].data + length_, out_ + k * length_);
      } else if (st.ok()) {
        st.fault = Fault::kServoError;
        st.id = ids_[k];
        st.error = e;
        t = Take::kFirstError;
      }
      if (st.ok() && (e & kErrorAlert) && !st.alert()) {
        st.id = ids_[k];
        st.error = e;
      }
    }
    if (st.ok() && !st.alert()) st.id = kBroadcastId;
    return t;
  }
  Fault expire(const Leftover& rest, BusStatus& st) {
    // An incomplete reply whose first k parts are valid: servo k broke the chain (it did not answer).
    const std::size_t valid = fast_reply_valid_prefix(rest.data, rest.size, n_, length_);
    if (valid > 0 && valid < n_) {
      st.id = ids_[valid];
      return Fault::kTimeout;
    }
    return bad_shape_ ? Fault::kBadReply : rest.fault();
  }
  void retry(std::vector<std::uint8_t>&) {}  // the same request again

 private:
  std::uint16_t length_;
  const std::uint8_t* ids_;
  std::size_t n_;
  std::uint8_t* out_;
  std::uint8_t* errors_;
  std::array<std::uint16_t, kMaxGroup> lengths_{};
  std::array<FastReplyEntry, kMaxGroup> entries_{};
  bool done_ = false;
  bool bad_shape_ = false;  ///< a fast reply of the wrong shape came (reported as BadReply, not Timeout)
};

/// Bulk Read (one status packet per servo) or Fast Bulk Read (one combined packet), a range per servo;
/// entry k's data go to out[offset_k] with offsets the running sum of the lengths.
///
/// Bulk Read keeps rules of its own that differ from Sync Read's: it counts every attempt as a transaction,
/// ignores non-status packets and unexpected status packets without counting them as stale, does not count
/// servo errors, calls an incomplete reply Corrupt only if bytes are left in the receiver, and retries
/// the whole request. They are kept as they were.
class BulkReadReplies {
 public:
  static constexpr Counted kCounted = Counted::kPerAttempt;

  BulkReadReplies(bool fast, const std::uint8_t* ids, const std::uint16_t* lengths, std::size_t n,
                  std::uint8_t* out, std::uint8_t* errors)
      : fast_(fast), ids_(ids), lengths_(lengths), n_(n), out_(out), errors_(errors) {
    std::size_t total = 0;
    for (std::size_t k = 0; k < n; ++k) {
      offset_[k] = total;
      total += lengths[k];
      bytes_ += fast ? lengths[k] + 4 : status_bytes(lengths[k]);
    }
  }

  BusStatus start() {
    got_.fill(0);
    received_ = 0;
    done_ = false;
    BusStatus st;
    st.id = kBroadcastId;
    return st;
  }
  ReplyWindow window() const { return ReplyWindow::wire(bytes_ + 10, n_); }
  bool complete() const { return done_ || received_ == n_; }

  Take take(const Packet& p, BusStatus& st) {
    if (!p.is_status()) return Take::kIgnore;
    return fast_ ? take_fast(p, st) : take_one(p, st);
  }
  Fault expire(const Leftover& rest, BusStatus& st) {
    name_first_missing(got_.data(), ids_, n_, st);
    return rest.size > 0 ? Fault::kCorrupt : Fault::kTimeout;
  }
  void retry(std::vector<std::uint8_t>&) {}  // the same request again

 private:
  /// The combined reply: its parts must carry the requested IDs in order.
  Take take_fast(const Packet& p, BusStatus& st) {
    if (p.id != kBroadcastId || split_fast_reply(p, lengths_, n_, entries_.data()) != static_cast<int>(n_))
      return Take::kStale;
    done_ = true;
    for (std::size_t k = 0; k < n_; ++k) {
      if (entries_[k].id != ids_[k]) {
        st.fault = Fault::kBadReply;
        st.id = ids_[k];
        st.error = 0;
        return Take::kPart;
      }
      if (errors_) errors_[k] = entries_[k].error;
      if (error_code(entries_[k].error) != ErrorCode::kNone) {
        record_error(st, k, entries_[k].error);
      } else if (out_) {
        std::copy(entries_[k].data, entries_[k].data + lengths_[k], out_ + offset_[k]);
      }
    }
    return Take::kPart;
  }
  /// One servo's packet: the first entry with its ID that has not answered yet (a wrong size drops it).
  Take take_one(const Packet& p, BusStatus& st) {
    for (std::size_t k = 0; k < n_; ++k) {
      if (got_[k] || ids_[k] != p.id) continue;
      const std::uint8_t e = p.error();
      if (error_code(e) == ErrorCode::kNone && p.data_size() != lengths_[k]) break;
      got_[k] = 1;
      ++received_;
      if (errors_) errors_[k] = e;
      if (error_code(e) != ErrorCode::kNone) {
        record_error(st, k, e);
      } else if (out_) {
        std::copy(p.data(), p.data() + lengths_[k], out_ + offset_[k]);
      }
      break;
    }
    return Take::kPart;
  }
  /// The first servo error is the one reported.
  void record_error(BusStatus& st, std::size_t k, std::uint8_t e) {
    if (!st.ok()) return;
    st.fault = Fault::kServoError;
    st.id = ids_[k];
    st.error = e;
  }

  bool fast_;
  const std::uint8_t* ids_;
  const std::uint16_t* lengths_;
  std::size_t n_;
  std::uint8_t* out_;
  std::uint8_t* errors_;
  std::size_t bytes_ = 0;                              ///< expected reply bytes
  std::array<std::size_t, kMaxGroup> offset_{};        ///< where entry k's data go in out
  std::array<std::uint8_t, kMaxGroup> got_{};          ///< answered in this attempt
  std::array<FastReplyEntry, kMaxGroup> entries_{};
  std::size_t received_ = 0;
  bool done_ = false;
};

/// Broadcast Ping: every servo answers in turn, so there is no "complete"; collect the Ping replies (three
/// data bytes) that arrive within the window.
class BroadcastPingReplies {
 public:
  static constexpr Counted kCounted = Counted::kNever;

  explicit BroadcastPingReplies(double timeout_s, std::vector<PingInfo>& found) : timeout_s_(timeout_s), found_(found) {}

  BusStatus start() { return BusStatus{}; }
  ReplyWindow window() const { return ReplyWindow::fixed(timeout_s_); }
  bool complete() const { return false; }
  Take take(const Packet& p, BusStatus&) {
    if (!p.is_status() || p.data_size() != 3) return Take::kIgnore;
    found_.push_back(PingInfo{p.id, static_cast<std::uint16_t>(get_le(p.data(), 2)), p.data()[2]});
    return Take::kPart;
  }
  Fault expire(const Leftover&, BusStatus&) { return Fault::kNone; }  // the window has passed: done
  void retry(std::vector<std::uint8_t>&) {}

 private:
  double timeout_s_;
  std::vector<PingInfo>& found_;
};

}  // namespace snakecpp::dynamixel::detail
