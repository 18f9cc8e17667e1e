// LogWriter (io/log_writer.hpp): the layout's header, a record of another shape refused before a byte is written,
// and a failed write that is an error, never silent, after which nothing more is written and the file is cut back
// to its last whole row.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "snakecpp/io/log_writer.hpp"
#include "snakecpp/planar/model.hpp"

namespace snakecpp {
namespace {

LogLayout planar_layout(int n) { return log_layout(PlanarModel<double>(n, 0.0685)); }

StepRecord record(int joints, double t) {
  StepRecord r;
  r.t = t;
  r.phi = VectorN<double>::Constant(joints, 0.5);
  r.u = VectorN<double>::Zero(joints);
  for (int i = 0; i < joints; i += 2) r.grounded.set(i);
  return r;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string temp_path(const char* name) { return ::testing::TempDir() + name; }

TEST(LogWriter, WritesTheHeaderAndOneFlushedRowPerRecord) {
  const std::string path = temp_path("log_writer_rows.csv");
  LogWriter log(path, planar_layout(9));
  log.write(record(9, 0.0));
  log.write(record(9, 0.05));
  // Flushed as written: readable before close.
  std::istringstream lines(read_all(path));
  std::string header, row;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("t,x_h,y_h,theta_h,", 0), 0u);
  int rows = 0;
  while (std::getline(lines, row)) {
    ++rows;
    EXPECT_NE(row.find(",101010101,"), std::string::npos) << row;
  }
  EXPECT_EQ(rows, 2);
  log.close();
}

TEST(LogWriter, RefusesARecordOfAnotherShapeBeforeWritingAnything) {
  const std::string path = temp_path("log_writer_shape.csv");
  LogWriter log(path, planar_layout(9));
  const std::string header_only = read_all(path);
  EXPECT_THROW(log.write(record(8, 0.0)), std::invalid_argument);   // 8 joints into a 9-joint log
  StepRecord beyond = record(9, 0.0);
  beyond.grounded.set(12);                                           // a wheel the log does not have
  EXPECT_THROW(log.write(beyond), std::invalid_argument);
  const double extra = 1.0;
  EXPECT_THROW(log.write(record(9, 0.0), &extra, 1), std::invalid_argument);  // an extra value with no column
  EXPECT_EQ(read_all(path), header_only);
  EXPECT_THROW(LogWriter(temp_path("log_writer_bad.csv"), LogLayout{{"x_h"}, 0, 0, {}}), std::invalid_argument);
}

TEST(LogWriter, AFailedWriteIsAnErrorAndNothingMoreIsWritten) {
  // /dev/full takes the open and fails every write with ENOSPC: a full disk.
  std::FILE* probe = std::fopen("/dev/full", "w");
  if (!probe) GTEST_SKIP() << "no /dev/full here";
  std::fclose(probe);
  try {
    LogWriter log("/dev/full", planar_layout(9));
    FAIL() << "the header's write to /dev/full did not fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
}

TEST(LogWriter, AWriteCutShortLeavesTheFileEndingWithItsLastWholeRow) {
  // A file-size limit (RLIMIT_FSIZE) makes the kernel write a row in part and then fail (EFBIG), as a disk that
  // fills up mid-row does (ENOSPC): the writer must cut the file back to the rows it reported written.
  const std::string path = temp_path("log_writer_cut.csv");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // by default the signal ends the process
  rlimit limited = saved;
  limited.rlim_cur = 2000;  // the header (~300 B) and a few rows (~250 B each); the limit falls inside a row
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);
  int written = 0;
  bool failed = false;
  {
    LogWriter log(path, planar_layout(9));
    for (int k = 0; k < 100 && !failed; ++k) {
      try {
        log.write(record(9, 0.05 * k));
        ++written;
      } catch (const std::runtime_error& e) {
        failed = true;
        EXPECT_NE(std::string(e.what()).find(std::strerror(EFBIG)), std::string::npos) << e.what();
      }
    }
    EXPECT_THROW(log.write(record(9, 99.0)), std::runtime_error);  // nothing after a failed write
  }  // the destructor closes the stream, whose close may write the rest of the buffer, and cuts back again
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  std::signal(SIGXFSZ, old_handler);
  ASSERT_TRUE(failed) << "no write failed under a 2000-byte file-size limit";
  const std::string text = read_all(path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the file ends inside a row";
  std::istringstream lines(text);
  std::string header, row;
  std::getline(lines, header);
  const auto fields = std::count(header.begin(), header.end(), ',');
  int rows = 0;
  while (std::getline(lines, row)) {
    ++rows;
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), fields) << "row " << rows << ": " << row;
  }
  EXPECT_EQ(rows, written) << "the file holds other rows than those reported written";
  EXPECT_GE(written, 2);
}

}  // namespace
}  // namespace snakecpp
