#pragma once
/// \file io/log_writer.hpp
/// log.csv: one row per control step, the same layout from every engine (`snakecpp simulate` on the kinematic
/// engine or MuJoCo, `snake-controller`) and for both models. Every row is flushed as it is written, so a crash
/// leaves a readable log up to the last step; a failed write is an error, never silent, and leaves the file cut back
/// to its last whole row (a full disk may have taken part of one).
///
/// Tutorial
/// --------
///     snakecpp::LogWriter log("runs/x/log.csv", snakecpp::log_layout(loop.model(), {"x_com", "y_com"}));
///     log.write(record, extra_values);      // extra_values: one double per extra column
///
/// Columns, in this order (docs/logs.md lists them with units):
///   t, the measured w (planar: x_h, y_h, theta_h, x_k, y_k, theta_k; 3D: x_h, y_h, z_h, roll_h, pitch_h,
///   theta_h, then the same with _k for the tail), the target w_d (the same names with a "d" after the quantity:
///   xd_h, ..., thetad_k), e_0 .. e_{W-1} (w_d - w), phi_0 .. phi_{J-1} (planar phi; 3D phi_bar), u_0 .. u_{J-1},
///   mode, grounded, V_m, V_u, stopped, slip, status, J, selected, then the loop's and the engine's extra columns.
/// `grounded` is a string of 0/1 from head to tail (1 = grounded); `stopped` and `selected` are 0/1.
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/control/loop.hpp"

namespace snakecpp {

/// The shape of a log: the regulated variables' names, the joint and wheel counts, the extra columns.
struct LogLayout {
  std::vector<std::string> w_names;  ///< the measured w's column names (6 planar, 12 in 3D)
  int joints = 0;                    ///< phi_* and u_* columns
  int wheels = 0;                    ///< characters of `grounded`
  std::vector<std::string> extra;    ///< extra columns, after `selected`
};

/// The layout of a log of `model` with the given extra columns.
template <class Model>
LogLayout log_layout(const Model& model, std::vector<std::string> extra = {}) {
  using T = ModelTraits<Model>;
  return {T::w_names(), T::joint_count(model), T::wheel_count(model), std::move(extra)};
}

/// The column names of a log.
inline std::vector<std::string> log_columns(const LogLayout& layout) {
  std::vector<std::string> c = {"t"};
  for (const auto& w : layout.w_names) c.push_back(w);
  for (const auto& w : layout.w_names) {  // x_h -> xd_h: the target of the same quantity
    const auto bar = w.rfind('_');
    c.push_back(w.substr(0, bar) + "d" + w.substr(bar));
  }
  for (std::size_t i = 0; i < layout.w_names.size(); ++i) c.push_back("e_" + std::to_string(i));
  for (int i = 0; i < layout.joints; ++i) c.push_back("phi_" + std::to_string(i));
  for (int i = 0; i < layout.joints; ++i) c.push_back("u_" + std::to_string(i));
  for (const char* s : {"mode", "grounded", "V_m", "V_u", "stopped", "slip", "status", "J", "selected"}) c.push_back(s);
  for (const auto& e : layout.extra) c.push_back(e);
  return c;
}

class LogWriter {
 public:
  /// Opens (truncates) `path` and writes the header. \throws std::runtime_error if it cannot.
  LogWriter(const std::string& path, LogLayout layout) : layout_(std::move(layout)), path_(path) {
    if (layout_.joints < 1 || layout_.joints > kMaxWheels || layout_.wheels < 1 || layout_.wheels > layout_.joints)
      throw std::invalid_argument("log: a layout of " + std::to_string(layout_.joints) + " joints and " +
                                  std::to_string(layout_.wheels) + " wheels is out of range: need 1 <= wheels <= " +
                                  "joints <= " + std::to_string(kMaxWheels));
    file_ = std::fopen(path.c_str(), "w");
    if (!file_) throw std::runtime_error("log: cannot open " + path + " for writing: " + std::strerror(errno));
    const auto cols = log_columns(layout_);
    for (size_t i = 0; i < cols.size(); ++i) put(std::fprintf(file_, "%s%s", i ? "," : "", cols[i].c_str()));
    put_char('\n');
    try {
      flush();
    } catch (...) {  // a constructor that throws runs no destructor: close the stream here, or it leaks
      std::fclose(file_);
      file_ = nullptr;
      throw;
    }
  }
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  ~LogWriter() {
    if (!file_) return;
    std::fclose(file_);
    if (failed_) cut_back_path();  // fclose may have written the rest of the failed row
  }

  /// The layout.
  const LogLayout& layout() const { return layout_; }

  /// Appends one row and flushes it. A record of another size than the layout's, or extra values of another count,
  /// is refused before anything is written. \throws std::runtime_error when the write fails (disk full, ...).
  template <int Dim>
  void write(const StepRecordT<Dim>& r, const double* extra, std::size_t extra_count) {
    if (!file_) throw std::runtime_error("log: write after close");
    if (failed_) throw std::runtime_error("log: write after a failed write of " + path_ + ": " + std::strerror(error_));
    if (static_cast<std::size_t>(Dim) != layout_.w_names.size() || r.phi.size() != layout_.joints ||
        r.u.size() != layout_.joints)
      throw std::invalid_argument("log: the record has " + std::to_string(Dim) + " regulated variables and " +
                                  std::to_string(r.phi.size()) + " joints, the log " +
                                  std::to_string(layout_.w_names.size()) + " and " + std::to_string(layout_.joints));
    if ((r.grounded >> layout_.wheels).any())
      throw std::invalid_argument("log: the record grounds a wheel beyond the log's " + std::to_string(layout_.wheels));
    if (extra_count != layout_.extra.size())
      throw std::invalid_argument("log: expected " + std::to_string(layout_.extra.size()) + " extra values, got " +
                                  std::to_string(extra_count));
    put(std::fprintf(file_, "%.4f", r.t));
    for (int i = 0; i < Dim; ++i) put(std::fprintf(file_, ",%.9g", r.w(i)));
    for (int i = 0; i < Dim; ++i) put(std::fprintf(file_, ",%.9g", r.w_d(i)));
    for (int i = 0; i < Dim; ++i) put(std::fprintf(file_, ",%.9g", r.error(i)));
    for (int i = 0; i < layout_.joints; ++i) put(std::fprintf(file_, ",%.9g", r.phi(i)));
    for (int i = 0; i < layout_.joints; ++i) put(std::fprintf(file_, ",%.9g", r.u(i)));
    put(std::fprintf(file_, ",%d,", r.mode));
    for (int i = 0; i < layout_.wheels; ++i) put_char(r.grounded.test(i) ? '1' : '0');
    put(std::fprintf(file_, ",%.9g,%.9g,%d,%.9g,%s,%.9g,%d", r.V_m, r.V_u, r.stopped ? 1 : 0, r.slip,
                     to_string(r.status), r.J, r.selected ? 1 : 0));
    for (std::size_t i = 0; i < extra_count; ++i) put(std::fprintf(file_, ",%.9g", extra[i]));
    put_char('\n');
    flush();
  }

  /// The same with the extra values as a vector.
  template <int Dim>
  void write(const StepRecordT<Dim>& r, const std::vector<double>& extra = {}) {
    write(r, extra.data(), extra.size());
  }

  /// Flushes and closes the file (also done by the destructor, which cannot report a failure: call close()).
  /// \throws std::runtime_error when the last data could not be written.
  void close() {
    if (!file_) return;
    std::FILE* f = file_;
    file_ = nullptr;
    const bool ok = !failed_ && std::fflush(f) == 0 && !std::ferror(f);
    const int err = failed_ ? error_ : errno;
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed) {
      failed_ = true;
      cut_back_path();
      throw std::runtime_error("log: writing " + path_ + " failed: " + std::strerror(err));
    }
  }

 private:
  void flush() {
    if (std::fflush(file_) == 0 && !std::ferror(file_)) {
      whole_ += pending_;
      pending_ = 0;
      return;
    }
    error_ = errno;
    failed_ = true;
    // A full disk may have taken part of the row: cut the file back to its last whole row, so that log.csv stays
    // readable line by line (issue 16). Truncating needs no space.
    (void)::ftruncate(::fileno(file_), static_cast<off_t>(whole_));
    throw std::runtime_error("log: writing " + path_ + " failed: " + std::strerror(error_));
  }
  /// After a failed write, once the stream is closed (its close may have written the rest of the buffer): the file
  /// back to its last whole row. A file that cannot be truncated (a pipe, a device) is left as it is.
  void cut_back_path() const { (void)::truncate(path_.c_str(), static_cast<off_t>(whole_)); }
  /// Counts what one fprintf / fputc handed to the stream (its return value; negative: an error, which ferror
  /// reports at the flush). The size of the whole rows is summed from these rather than asked of the stream with
  /// ftell after every row, which was a library call (and a possible lseek) in the inline-log control step.
  void put(int bytes) {
    if (bytes > 0) pending_ += bytes;
  }
  void put_char(char c) {
    if (std::fputc(c, file_) != EOF) ++pending_;
  }

  LogLayout layout_;
  std::string path_;
  std::FILE* file_ = nullptr;
  long whole_ = 0;       ///< the file's size after the last row that was written whole (opened "w": from 0)
  long pending_ = 0;     ///< bytes handed to the stream since the last successful flush
  bool failed_ = false;  ///< a write failed (the rows after it are not written)
  int error_ = 0;        ///< its errno
};

}  // namespace snakecpp
