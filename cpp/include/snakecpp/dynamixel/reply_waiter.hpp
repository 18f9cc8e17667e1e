#pragma once
/// \file reply_waiter.hpp
/// The one place where the driver waits for status packets: ReplyWaiter::transact() sends an instruction
/// (input flushed first), waits with a deadline computed from the baud rate and the expected reply size,
/// hands every valid packet to a *reply shape* that says whether it belongs to the reply, classifies what
/// is missing at the deadline into a Fault, keeps BusStats, and retries transient faults. Every Bus call
/// goes through it, so timeouts, counters and retries cannot drift apart between instructions.
///
/// Tutorial (how Bus uses it; the shapes of the instructions' replies are in replies.hpp)
/// -------------------------------------------------------------------------------------
///     // in Bus: encode the request into tx_, describe its reply, transact
///     encode_ping(tx_, id);
///     detail::StatusReply reply(id, /*data_len=*/3, /*expected=*/true);
///     BusStatus st = waiter_.transact(tx_, reply);
///
/// A reply shape is any class with these members (see replies.hpp for the ones the driver has):
///     static constexpr detail::Counted kCounted;           // how the call counts in BusStats::transactions
///     BusStatus start();                                   // resets per-attempt state, returns the status to fill
///     detail::ReplyWindow window() const;                  // what the deadline is computed from
///     bool complete() const;                               // true: stop waiting (the reply is whole or settled)
///     detail::Take take(const Packet& p, BusStatus& st);   // one valid packet: is it (part of) the reply?
///     Fault expire(const detail::Leftover& rest, BusStatus& st);  // deadline passed: name the servo, pick the fault
///     void retry(std::vector<std::uint8_t>& tx);           // before the next attempt: re-encode if need be
///
/// Why templates and not virtual functions: the shapes keep their state in fixed arrays on the caller's
/// stack, so a control cycle neither allocates nor pays for indirection; and the shapes are few and known.
#include <cstddef>
#include <cstdint>
#include <system_error>
#include <vector>

#include "snakecpp/dynamixel/bus_options.hpp"
#include "snakecpp/dynamixel/bus_status.hpp"
#include "snakecpp/dynamixel/packet.hpp"
#include "snakecpp/dynamixel/protocol.hpp"
#include "snakecpp/dynamixel/serial_port.hpp"

namespace snakecpp::dynamixel::detail {

/// What a reply shape makes of one valid packet. The waiter keeps the counters, so a shape only has to say
/// what the packet was.
enum class Take : std::uint8_t {
  kIgnore,      ///< not part of the reply, and not counted
  kStale,       ///< a valid packet that is not (part of) the awaited reply: counted in BusStats::stale
  kPart,        ///< (part of) the awaited reply
  kFirstError,  ///< (part of) the reply, carrying this attempt's first error number: BusStats::servo_errors
};

/// How a call counts in BusStats::transactions.
enum class Counted : std::uint8_t {
  kPerCall,     ///< once, however many attempts it takes
  kPerAttempt,  ///< once per transmission (Bulk Read has always counted this way)
  kNever,       ///< not at all (Broadcast Ping: a discovery, not a transaction)
};

/// What the deadline of an attempt is computed from.
class ReplyWindow {
 public:
  /// `bytes` on the wire (with a margin) in `replies` status packets: the wire time at the port's baud rate,
  /// plus the servos' Return Delay Time once per status packet, plus the port's latency allowance.
  static ReplyWindow wire(std::size_t bytes, std::size_t replies) { return ReplyWindow(bytes, replies, false, 0.0); }
  /// Exactly `seconds` (Broadcast Ping collects whatever answers within a time the caller chooses).
  static ReplyWindow fixed(double seconds) { return ReplyWindow(0, 0, true, seconds); }

  /// The timeout in seconds on `port` when each status packet is delayed by `return_delay_s`.
  double timeout_s(const SerialPort& port, double return_delay_s) const {
    return fixed_ ? seconds_ : port.timeout_for(bytes_, return_delay_s * static_cast<double>(replies_));
  }

 private:
  ReplyWindow(std::size_t bytes, std::size_t replies, bool fixed, double seconds)
      : bytes_(bytes), replies_(replies), fixed_(fixed), seconds_(seconds) {}
  std::size_t bytes_;    ///< expected bytes on the wire
  std::size_t replies_;  ///< expected status packets
  bool fixed_;           ///< use seconds_ as is
  double seconds_;       ///< the fixed timeout
};

/// What the receiver holds when the deadline passes: the evidence for Corrupt against Timeout.
struct Leftover {
  bool rejected = false;               ///< bytes arrived since the send that made no valid packet (skipped
                                       ///< bytes, false headers, CRC mismatches)
  const std::uint8_t* data = nullptr;  ///< the bytes not consumed yet (an incomplete packet, if any)
  std::size_t size = 0;                ///< how many

  /// The usual verdict: bytes that made no packet mean the reply was damaged (Corrupt); none at all mean it
  /// never came (Timeout). The difference matters to a user: noise on the line against a servo that is off.
  Fault fault() const { return rejected || size > 0 ? Fault::kCorrupt : Fault::kTimeout; }
};

/// The driver's receive side: the parser, the last packet, and the one wait loop (see the file comment).
class ReplyWaiter {
 public:
  /// Waits on `port` with the settings in `options` and counts into `stats` (all three outlive the waiter:
  /// they are members of the same Bus).
  ReplyWaiter(SerialPort& port, const BusOptions& options, BusStats& stats)
      : port_(port), options_(options), stats_(stats) {
    rx_.params.reserve(1024);  // the largest reply the parser accepts by default: no allocation per cycle
  }
  ReplyWaiter(const ReplyWaiter&) = delete;
  ReplyWaiter& operator=(const ReplyWaiter&) = delete;

  /// Accepts length fields up to `max_length` from now on (and forgets buffered bytes).
  void set_max_length(std::size_t max_length) { parser_ = Parser(max_length); }

  /// Sends `tx` and waits for the reply `reply` describes, retrying transient faults up to
  /// BusOptions::retries times. Returns the outcome of the last attempt, with `attempts` set.
  template <class Reply>
  BusStatus transact(std::vector<std::uint8_t>& tx, Reply& reply) {
    if (Reply::kCounted == Counted::kPerCall) ++stats_.transactions;
    for (int attempt = 0;; ++attempt) {
      if (Reply::kCounted == Counted::kPerAttempt) ++stats_.transactions;
      BusStatus st = reply.start();
      st.instruction = tx[kPrefixBytes];
      st.attempts = attempt + 1;
      try {
        if (send(tx)) {
          await(reply, reply.window().timeout_s(port_, options_.return_delay_s), st);
        } else {
          // The output stayed full for the packet's wire time: the line is stalled. A timeout like a reply that
          // never came (transient: retried), so that a stall costs bounded time.
          st.fault = Fault::kTimeout;
          st.error = 0;
          ++stats_.timeouts;
        }
      } catch (const std::system_error& e) {
        // The port itself failed (EIO: the adapter or the device is gone): a status like any other fault, so
        // that the caller's safe stop still runs; retrying a dead port only delays it.
        st.fault = Fault::kPort;
        st.os_error = e.code().value();
        st.error = 0;
        ++stats_.port_errors;
        return st;
      }
      if (!st.transient() || attempt >= options_.retries) return st;
      ++stats_.retries;
      reply.retry(tx);
    }
  }

  /// The last valid packet received.
  const Packet& last_reply() const { return rx_; }

 private:
  /// Flushes the input and sends `tx`: whatever arrives from now on can only answer this request (or be
  /// a very late answer to an earlier one; see the warning in bus.hpp). False: the output stalled
  /// (SerialPort::write_all).
  bool send(const std::vector<std::uint8_t>& tx) {
    port_.flush_input();
    parser_.reset();
    return port_.write_all(tx.data(), tx.size());
  }

  /// Reads what arrives within `timeout_s` into the parser.
  void receive(double timeout_s) {
    std::uint8_t buf[512];
    const std::size_t got = port_.read_some(buf, sizeof buf, timeout_s);
    if (got) parser_.push(buf, got);
  }

  /// Feeds packets to `reply` until it is complete or `timeout_s` has passed; then, if the reply is still
  /// incomplete, lets it name the missing servo and pick the fault from what the receiver holds.
  template <class Reply>
  void await(Reply& reply, double timeout_s, BusStatus& st) {
    const double deadline = monotonic_s() + timeout_s;
    const std::size_t rejected0 = parser_.crc_errors() + parser_.false_headers();
    const std::size_t skipped0 = parser_.discarded_bytes();
    for (;;) {
      while (!reply.complete() && parser_.next(rx_)) {
        switch (reply.take(rx_, st)) {
          case Take::kStale: ++stats_.stale; break;
          case Take::kFirstError: ++stats_.servo_errors; break;
          case Take::kIgnore: case Take::kPart: break;
        }
      }
      if (reply.complete()) return;
      const double left = deadline - monotonic_s();
      if (left <= 0) break;
      receive(left);
    }
    if (st.fault == Fault::kServoError) return;  // an answer beats a missing reply: report what the servo said
    Leftover rest;
    rest.rejected = parser_.crc_errors() + parser_.false_headers() > rejected0 || parser_.discarded_bytes() > skipped0;
    rest.data = parser_.pending_data();
    rest.size = parser_.pending();
    st.fault = reply.expire(rest, st);
    if (st.fault == Fault::kNone) return;  // the deadline was the normal end (Broadcast Ping)
    st.error = 0;
    ++(st.fault == Fault::kTimeout ? stats_.timeouts : stats_.corrupt);
  }

  SerialPort& port_;          ///< the line (a member of the Bus)
  const BusOptions& options_; ///< retries, return delay (of the Bus)
  BusStats& stats_;           ///< counters (of the Bus)
  Parser parser_;             ///< bytes -> packets
  Packet rx_;                 ///< the last packet received (reused: no allocation per cycle)
};

}  // namespace snakecpp::dynamixel::detail
