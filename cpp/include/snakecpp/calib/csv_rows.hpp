#pragma once
/// \file calib/csv_rows.hpp
/// Writing the rows of a timed CSV file one by one, as the take writers do (calib/motive_csv_writer.hpp,
/// calib/joint_log_writer.hpp): each row's time in whole microseconds, strictly increasing as written (what the
/// readers require), and each row flushed, so that a file cut short is readable up to its last row.
///
/// Tutorial
/// --------
///     TimedCsvRows rows(out);
///     std::string cells;
///     const double q[2] = {0.1, -0.2};
///     append_cells(cells, q, 2, "%.9f");          // ",0.100000000,-0.200000000"
///     rows.write("", 0.0125, cells);              // "0.012500,0.100000000,-0.200000000\n", flushed: true
///     rows.write("", 0.0125004, cells);           // the same microsecond: false, nothing written
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <ostream>
#include <string>

namespace snakecpp::calib {

/// Appends ",v" for each of the `n` values `v`, formatted by the printf format `fmt` of one double.
inline void append_cells(std::string& row, const double* v, std::size_t n, const char* fmt) {
  char buf[48];
  for (std::size_t k = 0; k < n; ++k) {
    buf[0] = ',';
    std::snprintf(buf + 1, sizeof buf - 1, fmt, v[k]);
    row += buf;
  }
}

/// Whether all `n` values are finite.
inline bool all_finite(const double* v, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(v[k])) return false;
  return true;
}

/// See the file comment.
class TimedCsvRows {
 public:
  explicit TimedCsvRows(std::ostream& out) : out_(out) {}

  /// Writes `prefix`, the time `t` [s] with microseconds, `cells` and a line end, and flushes. Returns false,
  /// writing nothing, when `t` is not finite or does not exceed the previous row's time as written.
  bool write(const std::string& prefix, double t, const std::string& cells) {
    if (!std::isfinite(t)) return false;
    const long long us = std::llround(t * 1e6);
    if (rows_ > 0 && us <= last_us_) return false;
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.6f", static_cast<double>(us) * 1e-6);
    out_ << prefix << buf << cells << "\n" << std::flush;
    last_us_ = us;
    ++rows_;
    return true;
  }

  /// Rows written.
  long rows() const { return rows_; }

 private:
  std::ostream& out_;
  long rows_ = 0;
  long long last_us_ = 0;  ///< the last row's time as written [us]
};

}  // namespace snakecpp::calib
