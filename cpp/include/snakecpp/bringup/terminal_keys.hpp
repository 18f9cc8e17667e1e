#pragma once
/// \file bringup/terminal_keys.hpp
/// The keys a user presses while a bring-up tool runs: the terminal on stdin in raw mode (each key at once, not
/// echoed) for as long as a TerminalKeys lives, polled without blocking. Ctrl-C still raises SIGINT.
///
/// Tutorial
/// --------
///     using namespace snakecpp::bringup;
///     TerminalKeys keys;                         // raw mode if stdin is a terminal; otherwise no keys at all
///     for (;;) {
///       const int k = keys.poll();               // -1: none pressed since the last call
///       if (k == ' ' || k == 'q') break;         // the e-stop keys of `snake-bringup jog`
///       ...
///     }
///     // the destructor puts the terminal back as it was (also when an exception leaves the scope)
///
/// Why only a terminal: a pipe or a file on stdin is not a user at a keyboard; a tool reading keys from it would stop
/// on whatever the pipe carries. Stop such a run with SIGINT / SIGTERM or its --duration.
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace snakecpp::bringup {

/// Raw-mode key input from stdin while it lives (a no-op when stdin is not a terminal).
class TerminalKeys {
 public:
  TerminalKeys() {
    if (!::isatty(STDIN_FILENO) || ::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));  // ISIG stays: Ctrl-C is still SIGINT
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  TerminalKeys(const TerminalKeys&) = delete;
  TerminalKeys& operator=(const TerminalKeys&) = delete;
  ~TerminalKeys() { restore(); }

  /// Whether keys are read (stdin is a terminal in raw mode).
  bool active() const { return active_; }
  /// The next key pressed (its byte), or -1 if none is waiting.
  int poll() {
    if (!active_) return -1;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0) return -1;
    unsigned char c = 0;
    return ::read(STDIN_FILENO, &c, 1) == 1 ? c : -1;
  }
  /// Puts the terminal back as it was (idempotent).
  void restore() {
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
    active_ = false;
  }

 private:
  termios saved_{};      ///< the terminal's settings before
  bool active_ = false;  ///< raw mode is on
};

}  // namespace snakecpp::bringup
