#pragma once
/// \file io/atomic_file.hpp
/// A result file that is either whole or absent: the text goes to a temporary file beside `path` (the same
/// directory, so that the rename cannot cross file systems), which is flushed, synced and renamed onto `path` only
/// when every byte was written. A full disk or a crash never leaves `path` empty or cut short, and never replaces
/// a previous whole file by a short one. A 0-byte controller.json was found after a full disk (issue 16); a short
/// calib.toml would be worse, since a config that includes it loads without complaint.
///
/// Tutorial
/// --------
///     snakecpp::io::AtomicFile file("run/summary.json");
///     if (std::FILE* f = file.get()) std::fprintf(f, "{\"ok\": true}\n");
///     if (!file.commit()) std::cerr << "prog: " << file.error() << "\n";   // "cannot write run/summary.json: ..."
///
/// A file that is never committed (an exception, an early return) is removed by the destructor, so `path` keeps
/// what it had. The temporary is created with mode 0644, as files written through std::ofstream are under the
/// usual umask, not mkstemp's 0600.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

namespace snakecpp::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".XXXXXX") {
    const int fd = ::mkstemp(tmp_.data());
    if (fd < 0) {
      error_ = errno;
      what_ = "cannot create a temporary file beside it";
      return;
    }
    ::fchmod(fd, 0644);
    f_ = ::fdopen(fd, "w");
    if (!f_) {
      error_ = errno;
      what_ = "cannot create a temporary file beside it";
      ::close(fd);
      ::unlink(tmp_.c_str());
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (!f_) return;
    std::fclose(f_);  // commit() was not reached: nothing replaces `path`
    ::unlink(tmp_.c_str());
  }

  /// The stream to write to; nullptr when the temporary could not be made (commit() then returns false).
  std::FILE* get() const { return f_; }

  /// Writes `text` whole (a convenience for text built in memory).
  void write(const std::string& text) {
    if (f_ && !text.empty()) std::fwrite(text.data(), 1, text.size(), f_);
  }

  /// Flushes, syncs, closes and renames onto the path. Returns false if any step failed, and then error() says
  /// which step and why, and neither the temporary nor a changed `path` is left behind.
  bool commit() {
    if (!f_) return false;
    const bool written = std::fflush(f_) == 0 && !std::ferror(f_);
    if (!written) error_ = errno;
    const bool synced = written && ::fsync(::fileno(f_)) == 0;
    if (written && !synced) error_ = errno;
    const bool closed = std::fclose(f_) == 0;
    if (synced && !closed) error_ = errno;
    f_ = nullptr;
    if (!(written && synced && closed)) {
      what_ = "writing it failed";
      ::unlink(tmp_.c_str());
      return false;
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      error_ = errno;
      what_ = "renaming the temporary onto it failed";
      ::unlink(tmp_.c_str());
      return false;
    }
    return true;
  }

  /// After a failed commit(): "cannot write PATH: STEP: REASON". Empty while nothing has failed.
  std::string error() const {
    if (what_.empty()) return {};
    // A failed fflush can leave errno at 0 (a short write the library did not attribute): say EIO then.
    return "cannot write " + path_ + ": " + what_ + ": " + std::strerror(error_ ? error_ : EIO);
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string tmp_;
  std::FILE* f_ = nullptr;
  int error_ = 0;
  std::string what_;
};

}  // namespace snakecpp::io
