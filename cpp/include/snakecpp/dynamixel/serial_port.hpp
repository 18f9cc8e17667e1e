#pragma once
/// \file dynamixel/serial_port.hpp
/// A POSIX serial port for the Dynamixel bus: raw 8N1, any baud rate the driver accepts (standard and
/// non-standard rates up to 4.5 Mbps through Linux termios2/BOTHER), the low-latency flag, and read
/// timeouts computed from the baud rate and the expected reply length plus a latency allowance.
///
/// Tutorial
/// --------
///     using namespace snakecpp::dynamixel;
///     SerialPort port;
///     port.open("/dev/ttyUSB0", {/*baud=*/4000000, /*latency_allowance_s=*/0.002});
///     port.write_all(bytes, n);
///     std::size_t got = port.read_some(buf, sizeof buf, port.timeout_for(reply_bytes));
///
/// It also works on the slave side of a pseudo-terminal (the emulated bus); there the baud rate is only
/// recorded and the low-latency ioctl is not supported (low_latency() reports false).
///
/// \warning USB-serial adapters (U2D2, FTDI) hold received bytes for up to their *latency timer* before
/// passing them on: 16 ms by default on FTDI chips. With the default, every reply arrives up to 16 ms late
/// and a 200 Hz loop cannot work; either set the timer to 1 ms
/// (`echo 1 > /sys/bus/usb-serial/devices/ttyUSB0/latency_timer`, or the low-latency flag, which the FTDI
/// driver maps to 1 ms) or raise `latency_allowance_s` above the timer. latency_timer_ms() reads the value.
#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace snakecpp::dynamixel {

namespace detail {
/// The kernel's `struct termios2` (asm-generic layout), declared here so that <asm/termbits.h> — which
/// clashes with glibc's <termios.h> — is not needed.
struct KernelTermios2 {
  tcflag_t c_iflag;  ///< input modes
  tcflag_t c_oflag;  ///< output modes
  tcflag_t c_cflag;  ///< control modes
  tcflag_t c_lflag;  ///< local modes
  cc_t c_line;       ///< line discipline
  cc_t c_cc[19];     ///< control characters (kernel NCCS = 19)
  speed_t c_ispeed;  ///< input speed in bit/s
  speed_t c_ospeed;  ///< output speed in bit/s
};
/// ioctl numbers TCGETS2 / TCSETS2 (asm-generic).
inline const unsigned long kTcgets2 = _IOR('T', 0x2A, KernelTermios2);
inline const unsigned long kTcsets2 = _IOW('T', 0x2B, KernelTermios2);
/// c_cflag speed mask and the "speed in c_ospeed" marker (asm-generic termbits).
inline constexpr tcflag_t kCbaud = 0010017;
inline constexpr tcflag_t kBother = 0010000;

/// Sets an arbitrary baud rate on `fd` through termios2. Returns false (errno set) if the driver refuses.
inline bool set_custom_baud(int fd, int baud) {
  KernelTermios2 t{};
  if (ioctl(fd, kTcgets2, &t) != 0) return false;
  t.c_cflag &= ~kCbaud;
  t.c_cflag |= kBother;
  t.c_ispeed = static_cast<speed_t>(baud);
  t.c_ospeed = static_cast<speed_t>(baud);
  return ioctl(fd, kTcsets2, &t) == 0;
}
/// The output speed configured on `fd` in bit/s (0 if unknown).
inline int get_baud(int fd) {
  KernelTermios2 t{};
  if (ioctl(fd, kTcgets2, &t) != 0) return 0;
  return static_cast<int>(t.c_ospeed);
}
/// Seconds on a monotonic clock.
inline double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace detail

/// Settings of a SerialPort.
struct SerialOptions {
  int baud = 57600;                   ///< bit/s; the XH430 factory default is 57600 (Baud Rate index 1)
  double latency_allowance_s = 0.004; ///< added to every read timeout: OS + adapter latency (see the warning)
  bool low_latency = true;            ///< ask the driver for ASYNC_LOW_LATENCY (FTDI: latency timer 1 ms)
};

/// A raw serial port (or pty slave) opened for the Dynamixel bus.
class SerialPort {
 public:
  SerialPort() = default;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort() { close(); }

  /// Opens `path` in raw 8N1 mode at `options.baud`. \throws std::system_error naming the path and step.
  void open(const std::string& path, const SerialOptions& options) {
    close();
    if (options.baud < 9600 || options.baud > 4500000)
      throw std::invalid_argument("baud = " + std::to_string(options.baud) +
                                  " is out of range: need 9600 <= baud <= 4500000");
    if (!(options.latency_allowance_s >= 0.0 && options.latency_allowance_s <= 1.0))
      throw std::invalid_argument("latency_allowance_s = " + std::to_string(options.latency_allowance_s) +
                                  " is out of range: need 0 <= latency_allowance_s <= 1");
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "open serial port " + path);
    path_ = path;
    options_ = options;
    termios t{};
    if (tcgetattr(fd_, &t) != 0) fail("tcgetattr");
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (tcsetattr(fd_, TCSANOW, &t) != 0) fail("tcsetattr");
    set_baud(options.baud);
    low_latency_ = false;
    if (options.low_latency) {
      serial_struct ss{};
      if (ioctl(fd_, TIOCGSERIAL, &ss) == 0) {
        ss.flags |= ASYNC_LOW_LATENCY;
        low_latency_ = ioctl(fd_, TIOCSSERIAL, &ss) == 0;
      }
    }
    tcflush(fd_, TCIOFLUSH);
  }

  /// Changes the baud rate. \throws std::system_error if the driver refuses the rate.
  void set_baud(int baud) {
    if (!detail::set_custom_baud(fd_, baud)) fail("set baud rate " + std::to_string(baud));
    options_.baud = baud;
  }

  /// Closes the port (no-op if closed).
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  /// Whether the port is open.
  bool is_open() const { return fd_ >= 0; }
  /// The device path.
  const std::string& path() const { return path_; }
  /// The file descriptor (-1 when closed).
  int fd() const { return fd_; }
  /// The baud rate in bit/s.
  int baud() const { return options_.baud; }
  /// The configured latency allowance in seconds.
  double latency_allowance_s() const { return options_.latency_allowance_s; }
  /// Sets the latency allowance in seconds.
  void set_latency_allowance_s(double s) { options_.latency_allowance_s = s; }
  /// Whether the low-latency flag was accepted by the driver.
  bool low_latency() const { return low_latency_; }

  /// Seconds one byte takes on the wire (10 bits: start, 8 data, stop).
  double byte_time_s() const { return 10.0 / options_.baud; }
  /// Read timeout for a reply of `bytes` bytes: wire time plus `extra_s` (e.g. return delay) plus the
  /// latency allowance.
  double timeout_for(std::size_t bytes, double extra_s = 0.0) const {
    return static_cast<double>(bytes) * byte_time_s() + extra_s + options_.latency_allowance_s;
  }

  /// Writes all `n` bytes, waiting while the output buffer is full, but no longer than timeout_for(n): the bytes'
  /// wire time plus the latency allowance. Returns false when the buffer stayed full until then (part of the bytes
  /// may have gone out). A line that drains at its baud rate never takes that long; one that does not (a stalled
  /// reader on the pseudo-terminal, an adapter that stopped sending) would otherwise block the caller for as long
  /// as the stall lasts, and the safe stop's time bound with it. \throws std::system_error on an I/O error.
  [[nodiscard]] bool write_all(const std::uint8_t* data, std::size_t n) {
    const double deadline = detail::monotonic_s() + timeout_for(n);
    std::size_t done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd_, data + done, n - done);
      if (w > 0) {
        done += static_cast<std::size_t>(w);
      } else if (w < 0 && (errno == EAGAIN || errno == EINTR)) {
        const double left = deadline - detail::monotonic_s();
        if (left <= 0) {
          bytes_written_ += done;
          return false;
        }
        pollfd p{fd_, POLLOUT, 0};
        ::poll(&p, 1, static_cast<int>(std::ceil(std::min(left, 0.010) * 1e3)));
      } else {
        fail("write");
      }
    }
    bytes_written_ += n;
    return true;
  }

  /// Reads whatever arrives within `timeout_s` (returns as soon as at least one byte is there; 0 on
  /// timeout). \throws std::system_error on a read error (e.g. the adapter was unplugged).
  std::size_t read_some(std::uint8_t* buf, std::size_t cap, double timeout_s) {
    const double deadline = detail::monotonic_s() + (timeout_s > 0 ? timeout_s : 0);
    for (;;) {
      const ssize_t r = ::read(fd_, buf, cap);
      if (r > 0) {
        bytes_read_ += static_cast<std::size_t>(r);
        return static_cast<std::size_t>(r);
      }
      if (r < 0 && errno != EAGAIN && errno != EINTR) fail("read");
      const double left = deadline - detail::monotonic_s();
      if (left <= 0) return 0;
      pollfd p{fd_, POLLIN, 0};
      timespec ts{static_cast<time_t>(left), static_cast<long>((left - static_cast<double>(static_cast<time_t>(left))) * 1e9)};
      ::ppoll(&p, 1, &ts, nullptr);
    }
  }

  /// Discards received bytes not read yet.
  void flush_input() {
    if (fd_ < 0) return;
    tcflush(fd_, TCIFLUSH);
    std::uint8_t junk[256];
    while (::read(fd_, junk, sizeof junk) > 0) {
    }
  }

  /// Total bytes written since open.
  std::size_t bytes_written() const { return bytes_written_; }
  /// Total bytes read since open.
  std::size_t bytes_read() const { return bytes_read_; }

  /// The latency timer of a USB-serial adapter in ms (sysfs), or -1 if the device has none (pty, native UART).
  int latency_timer_ms() const {
    char real[PATH_MAX];
    if (!::realpath(path_.c_str(), real)) return -1;
    const char* base = std::strrchr(real, '/');
    base = base ? base + 1 : real;
    std::ifstream f(std::string("/sys/bus/usb-serial/devices/") + base + "/latency_timer");
    int ms = -1;
    if (f >> ms) return ms;
    return -1;
  }

 private:
  /// Throws std::system_error for `what` with errno, naming the port.
  [[noreturn]] void fail(const std::string& what) {
    const int e = errno;
    throw std::system_error(e, std::generic_category(), what + " on " + path_);
  }

  int fd_ = -1;                   ///< file descriptor
  std::string path_;              ///< device path
  SerialOptions options_;         ///< current settings
  bool low_latency_ = false;      ///< whether ASYNC_LOW_LATENCY was accepted
  std::size_t bytes_written_ = 0; ///< counter
  std::size_t bytes_read_ = 0;    ///< counter
};

}  // namespace snakecpp::dynamixel
