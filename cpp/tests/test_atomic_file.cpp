// AtomicFile (io/atomic_file.hpp): a committed file holds exactly what was written, an uncommitted one leaves the
// path as it was, and a write cut short by a full disk leaves the previous whole file and says why.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "snakecpp/io/atomic_file.hpp"

namespace snakecpp::io {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The files in `dir` whose names start with `stem` (the target and any temporary beside it).
int files_starting_with(const std::string& dir, const std::string& stem) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind(stem, 0) == 0) ++count;
  return count;
}

std::string fresh_dir(const char* name) {
  const std::string dir = ::testing::TempDir() + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(AtomicFile, ACommittedFileHoldsExactlyWhatWasWrittenAndNothingElseIsLeft) {
  const std::string dir = fresh_dir("atomic_commit");
  const std::string path = dir + "/out.toml";
  {
    std::ofstream old(path);
    old << "old = 1\n";
  }
  AtomicFile f(path);
  ASSERT_NE(f.get(), nullptr);
  f.write("[calibration]\nlink_length = 0.0685\n");
  EXPECT_EQ(read_all(path), "old = 1\n");  // nothing replaces the path before the commit
  ASSERT_TRUE(f.commit()) << f.error();
  EXPECT_EQ(read_all(path), "[calibration]\nlink_length = 0.0685\n");
  EXPECT_EQ(files_starting_with(dir, "out.toml"), 1) << "a temporary was left beside it";
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::others_read,
            std::filesystem::perms::others_read);  // 0644, not mkstemp's 0600
  EXPECT_TRUE(f.error().empty());
}

TEST(AtomicFile, AFileNeverCommittedLeavesThePathAsItWas) {
  const std::string dir = fresh_dir("atomic_abandon");
  const std::string path = dir + "/out.toml";
  {
    AtomicFile f(path);
    f.write("half a file");
  }  // an exception or an early return: the destructor removes the temporary
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(files_starting_with(dir, "out.toml"), 0);
}

TEST(AtomicFile, AWriteCutShortByAFullDiskKeepsThePreviousFileWholeAndSaysWhy) {
  // RLIMIT_FSIZE makes the kernel refuse the bytes past the limit with EFBIG, as a full disk refuses them with
  // ENOSPC.
  const std::string dir = fresh_dir("atomic_full");
  const std::string path = dir + "/calib.toml";
  const std::string previous = "[calibration]\nlink_length = 0.07\n";
  {
    std::ofstream old(path);
    old << previous;
  }
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit limited = saved;
  limited.rlim_cur = 1000;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);
  bool committed = true;
  std::string error;
  {
    AtomicFile f(path);
    f.write(std::string(5000, 'x'));
    committed = f.commit();
    error = f.error();
  }
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_FALSE(committed);
  EXPECT_EQ(read_all(path), previous) << "the previous whole file was replaced by a short one";
  EXPECT_EQ(files_starting_with(dir, "calib.toml"), 1) << "a temporary was left beside it";
  EXPECT_NE(error.find("cannot write " + path), std::string::npos) << error;
  EXPECT_NE(error.find(std::strerror(EFBIG)), std::string::npos) << error;
}

TEST(AtomicFile, AFolderThatCannotHoldTheTemporaryIsAnErrorNamingThePath) {
  const std::string path = ::testing::TempDir() + "no_such_folder_for_atomic_file/out.toml";
  AtomicFile f(path);
  EXPECT_EQ(f.get(), nullptr);
  EXPECT_FALSE(f.commit());
  EXPECT_NE(f.error().find("cannot write " + path + ": cannot create a temporary file beside it"), std::string::npos)
      << f.error();
}

}  // namespace
}  // namespace snakecpp::io
