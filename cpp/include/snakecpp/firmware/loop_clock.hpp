#pragma once
/// \file firmware/loop_clock.hpp
/// The clocks of the fixed-rate loop: real time (absolute deadlines with clock_nanosleep) or the emulator's
/// virtual clock (`--no-realtime`).
///
/// Tutorial
/// --------
///     RealTimeClock clock(0.005);                 // 200 Hz
///     clock.start();
///     for (int k = 0; ; ++k) {
///       double late = clock.wait(k, &stop);       // sleeps until t0 + k dt; returns how late it woke [s]
///       ... one cycle ...
///       bool missed = clock.now() > clock.deadline(k + 1);
///     }
///
/// Real time: deadlines are absolute (t0 + k dt on CLOCK_MONOTONIC), so a slow cycle does not shift the ones
/// after it, and a late cycle runs at once. A signal interrupts the sleep (EINTR) and wait() returns early when
/// `*stop` is set. Virtual time: wait(k) advances the emulated servos to k dt (Emulator::advance), so the servos
/// move exactly dt between two cycles however long a cycle takes; deadlines are never missed.
///
/// \warning For steady 200 Hz and more on a loaded machine, run with a real-time priority (e.g.
/// `chrt -f 50 snake-controller ...`) and the USB adapter's latency timer at 1 ms (docs/firmware.md).
#include <time.h>

#include <cerrno>
#include <cmath>
#include <csignal>

#include "snakecpp/dynamixel/emulator.hpp"

namespace snakecpp::firmware {

/// The interface of a loop clock.
class LoopClock {
 public:
  virtual ~LoopClock() = default;
  /// Starts the clock: deadline(0) is now.
  void start() { resume(0.0); }
  /// Sets the clock so that now() is `t`: after a pause (the recovery of a rebooted servo), the cycles go on from
  /// where they stopped, with their deadlines k dt shifted by the pause.
  virtual void resume(double t) = 0;
  /// Waits until deadline(k); returns the wake-up lateness [s] (0 in virtual time). Returns early if `*stop`.
  virtual double wait(int k, const volatile std::sig_atomic_t* stop) = 0;
  /// The loop time now [s] (0 at start).
  virtual double now() const = 0;
  /// Deadline of cycle k on the loop time axis [s].
  double deadline(int k) const { return k * dt_; }
  /// The period [s].
  double dt() const { return dt_; }
  /// Whether deadlines are real.
  virtual bool realtime() const = 0;

 protected:
  explicit LoopClock(double dt) : dt_(dt) {}
  double dt_;  ///< period
};

/// Seconds on CLOCK_MONOTONIC.
inline double monotonic_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Absolute deadlines on CLOCK_MONOTONIC.
class RealTimeClock final : public LoopClock {
 public:
  /// A clock of period `dt` [s] that sleeps until `spin` seconds before each deadline and spins on the clock
  /// for the rest (0: sleep to the deadline itself).
  explicit RealTimeClock(double dt, double spin = 0.0) : LoopClock(dt), spin_ns_(static_cast<long long>(spin * 1e9 + 0.5)) {}
  void resume(double t) override {
    timespec now_ts{};
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    long long ns = static_cast<long long>(now_ts.tv_sec) * 1000000000LL + now_ts.tv_nsec - std::llround(t * 1e9);
    t0_.tv_sec = static_cast<time_t>(ns / 1000000000LL);
    t0_.tv_nsec = static_cast<long>(ns % 1000000000LL);
    t0s_ = static_cast<double>(t0_.tv_sec) + 1e-9 * static_cast<double>(t0_.tv_nsec);
  }
  double wait(int k, const volatile std::sig_atomic_t* stop) override {
    // Deadline as an integer timespec: no drift from adding dt in floating point k times.
    const long long ns = static_cast<long long>(t0_.tv_nsec) + static_cast<long long>(k * dt_ * 1e9 + 0.5);
    timespec d{};
    d.tv_sec = t0_.tv_sec + static_cast<time_t>(ns / 1000000000LL);
    d.tv_nsec = static_cast<long>(ns % 1000000000LL);
    // Sleep to `spin` before the deadline (the kernel's wake-up is late by its timer slack and scheduling), then
    // spin on clock_gettime (vDSO, no syscall) to the deadline itself.
    timespec w = d;
    if (spin_ns_ > 0) {
      long long wn = static_cast<long long>(w.tv_sec) * 1000000000LL + w.tv_nsec - spin_ns_;
      w.tv_sec = static_cast<time_t>(wn / 1000000000LL);
      w.tv_nsec = static_cast<long>(wn % 1000000000LL);
    }
    for (;;) {
      if (stop && *stop) break;
      const int r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &w, nullptr);
      if (r == 0 || r != EINTR) break;
    }
    if (spin_ns_ > 0) {
      timespec now_ts{};
      for (;;) {
        if (stop && *stop) break;
        clock_gettime(CLOCK_MONOTONIC, &now_ts);
        if (now_ts.tv_sec > d.tv_sec || (now_ts.tv_sec == d.tv_sec && now_ts.tv_nsec >= d.tv_nsec)) break;
      }
    }
    const double late = now() - deadline(k);
    return late > 0 ? late : 0.0;
  }
  double now() const override { return monotonic_now() - t0s_; }
  bool realtime() const override { return true; }

 private:
  long long spin_ns_ = 0;  ///< spin before each deadline [ns]
  timespec t0_{};          ///< start
  double t0s_ = 0;         ///< start [s]
};

/// The emulator's virtual clock.
class VirtualClock final : public LoopClock {
 public:
  /// A clock of period `dt` driving `emu` (which must have virtual_time = true).
  VirtualClock(double dt, dynamixel::Emulator& emu) : LoopClock(dt), emu_(emu) {}
  void resume(double t) override { t0_ = emu_.time() - t; }
  double wait(int k, const volatile std::sig_atomic_t* stop) override {
    if (stop && *stop) return 0.0;
    const double target = t0_ + deadline(k);
    const double left = target - emu_.time();
    if (left > 0) emu_.advance(left);
    return 0.0;
  }
  double now() const override { return emu_.time() - t0_; }
  bool realtime() const override { return false; }

 private:
  dynamixel::Emulator& emu_;  ///< the servos
  double t0_ = 0;             ///< emulator time at start
};

}  // namespace snakecpp::firmware
