#pragma once
/// \file calib/joint_log_writer.hpp
/// Writes a joint log in the `t, joint_1, ..., joint_{2n-1}` layout that calib/joint_log.hpp reads: what
/// `snake-bringup record` writes as joints.csv.
///
/// Tutorial
/// --------
///     std::ofstream file("joints.csv");
///     snakecpp::calib::JointLogWriter w(file, 2 * 9 - 1);    // header t,joint_1,...,joint_17, flushed
///     std::vector<double> q(17, 0.0);                        // slot order: joint_1 = phi_0, joint_2 = pitch_0, ...
///     w.row(0.010, q);                                       // one row, flushed
///     // read back: read_joint_log("joints.csv", 9)
///
/// Angles are radians in the robot's convention (odd joints yaw, even pitch, the paper's numbering), written with 9
/// decimals; times with microseconds. Each row is flushed as it is written, so a recording cut short is readable.
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/calib/csv_rows.hpp"

namespace snakecpp::calib {

/// See the file comment.
class JointLogWriter {
 public:
  /// Writes the header for `joints` columns (2n - 1) to `out` and flushes it.
  JointLogWriter(std::ostream& out, int joints) : out_(out), joints_(joints) {
    if (joints < 1) throw std::invalid_argument("JointLogWriter: joints = " + std::to_string(joints) + ": need >= 1");
    out_ << "t";
    for (int j = 1; j <= joints; ++j) out_ << ",joint_" << j;
    out_ << "\n" << std::flush;
  }

  /// One row at time `t` [s] of the angles `q` (one per joint, slot order) [rad]. Flushed. Returns false, writing
  /// nothing, when `t` as written does not exceed the previous row's, or a value is not finite.
  /// \throws std::invalid_argument when q does not have one value per joint.
  bool row(double t, const std::vector<double>& q) {
    if (static_cast<int>(q.size()) != joints_)
      throw std::invalid_argument("JointLogWriter: " + std::to_string(q.size()) + " angles for " +
                                  std::to_string(joints_) + " joints");
    if (!all_finite(q.data(), q.size())) return false;
    std::string cells;
    append_cells(cells, q.data(), q.size(), "%.9f");
    return rows_.write("", t, cells);
  }

  /// Rows written.
  long rows() const { return rows_.rows(); }

 private:
  std::ostream& out_;
  int joints_;
  TimedCsvRows rows_{out_};
};

}  // namespace snakecpp::calib
