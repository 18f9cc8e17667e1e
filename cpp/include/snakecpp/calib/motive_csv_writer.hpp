#pragma once
/// \file calib/motive_csv_writer.hpp
/// Writes two rigid bodies' poses in the layout of a Motive CSV export (format 1.25), the layout that
/// calib/motive_csv.hpp reads: what `snake-bringup record` writes as take.csv.
///
/// Tutorial
/// --------
///     std::ofstream file("take.csv");
///     snakecpp::calib::MotiveCsvWriter w(file, {"head", 1}, {"tail", 2});   // the header rows, flushed
///     snakecpp::mocap::MotivePose head, tail;                                // position [m], quaternion X Y Z W
///     w.frame(0, 0.004, &head, &tail);                                       // one row, flushed
///     w.frame(1, 0.012, &head, nullptr);                                     // the tail untracked: blank cells
///     // read back: read_motive_csv("take.csv", mocap) with [mocap] head_body = "head", tail_body = "tail"
///
/// What it writes:
///
///     Format Version,1.25,Take Name,snakecpp record,Rotation Type,Quaternion,Length Units,Meters,Coordinate Space,Global
///     (blank)
///     ,Type,Rigid Body,... (7 columns per body)
///     ,Name,head,...,tail,...
///     ,ID,1,...,2,...
///     ,Parent,,...
///     ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,...
///     Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,X,Y,Z,W,X,Y,Z
///     0,0.004000,0.000000000,0.382683432,0.000000000,0.923879533,1.000000,0.050000,-0.300000,...
///
/// Poses are written as given, in Motive's frame (the caller does not map them to the floor: the calibration does,
/// with [mocap] up_axis). Times have microseconds, positions micrometres, quaternions 9 decimals. No Export Frame
/// Rate or frame counts: the rows are flushed one by one, so a recording cut short is still a readable take, and
/// its length is not known while it is written.
#include <ostream>
#include <string>

#include "snakecpp/calib/csv_rows.hpp"
#include "snakecpp/mocap/motive_frame.hpp"

namespace snakecpp::calib {

/// A rigid body of the take: its name (as [mocap] head_body / tail_body name it) and its streaming id.
struct MotiveBody {
  std::string name;
  int id = 0;
};

/// See the file comment.
class MotiveCsvWriter {
 public:
  /// Writes the header rows for the bodies `head` and `tail` to `out` and flushes it.
  MotiveCsvWriter(std::ostream& out, const MotiveBody& head, const MotiveBody& tail,
                  const std::string& take_name = "snakecpp record")
      : out_(out) {
    out_ << "Format Version,1.25,Take Name," << take_name
         << ",Rotation Type,Quaternion,Length Units,Meters,Coordinate Space,Global\n\n";
    std::string type = ",Type", name = ",Name", id = ",ID", parent = ",Parent", comp = ",", axis = "Frame,Time (Seconds)";
    for (const MotiveBody* b : {&head, &tail})
      for (int c = 0; c < 7; ++c) {
        type += ",Rigid Body";
        name += "," + b->name;
        id += "," + std::to_string(b->id);
        parent += ",";
        comp += c < 4 ? ",Rotation" : ",Position";
        axis += std::string(",") + "XYZWXYZ"[c];
      }
    out_ << type << "\n" << name << "\n" << id << "\n" << parent << "\n" << comp << "\n" << axis << "\n" << std::flush;
  }

  /// One row: frame number `index`, time `t` [s], and each body's pose, nullptr where it is untracked (its cells
  /// are left blank, as Motive leaves them). Flushed. Returns false, writing nothing, when `t` as written does not
  /// exceed the previous row's (the reader requires increasing times) or is not finite, or a pose is not finite.
  bool frame(long index, double t, const mocap::MotivePose* head, const mocap::MotivePose* tail) {
    std::string cells;
    for (const mocap::MotivePose* p : {head, tail}) {
      if (!p) {
        cells += ",,,,,,,";
        continue;
      }
      if (!all_finite(p->orientation, 4) || !all_finite(p->position, 3)) return false;
      append_cells(cells, p->orientation, 4, "%.9f");
      append_cells(cells, p->position, 3, "%.6f");
    }
    return rows_.write(std::to_string(index) + ",", t, cells);
  }

  /// Rows written.
  long rows() const { return rows_.rows(); }

 private:
  std::ostream& out_;
  TimedCsvRows rows_{out_};
};

}  // namespace snakecpp::calib
