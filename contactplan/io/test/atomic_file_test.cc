#include "contactplan/io/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "contactplan/io/error.h"
#include "contactplan/io/temporary_directory.h"

namespace contactplan::io {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("contactplan_io_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(AtomicFile, WriteThenReadRoundTripsAndCreatesParents) {
  const auto dir = TempDir("roundtrip");
  const std::string path = (dir / "a" / "b" / "out.json").string();
  WriteFileAtomically(path, "{\"x\": 1}\n");
  EXPECT_EQ(ReadFile(path), "{\"x\": 1}\n");
  WriteFileAtomically(path, "second");
  EXPECT_EQ(ReadFile(path), "second");
  // No temporary files are left beside the destination.
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "a" / "b")) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, ReadingAMissingFileIsAnInputErrorNamingThePath) {
  try {
    ReadFile("/nonexistent/contactplan/task.yaml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/contactplan/task.yaml");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/contactplan/task.yaml"), std::string::npos);
  }
}

TEST(InputErrorMessage, NamesFileLineFieldAndExpectation) {
  const InputError e("task.yaml", "robot.stiffness", "expected a positive number", 12);
  EXPECT_STREQ(e.what(), "task.yaml:12: field 'robot.stiffness': expected a positive number");
}

// A temporary directory is fresh, under the system's temporary directory, named after its prefix,
// and removed with its contents when it goes out of scope.
TEST(TemporaryDirectory, IsFreshAndRemovedWithItsContents) {
  std::filesystem::path path;
  {
    const TemporaryDirectory a("contactplan_io_test_tmp_");
    const TemporaryDirectory b("contactplan_io_test_tmp_");
    path = a.path();
    EXPECT_NE(a.path(), b.path());
    EXPECT_TRUE(std::filesystem::is_directory(path));
    EXPECT_EQ(path.parent_path(), std::filesystem::temp_directory_path());
    EXPECT_EQ(path.filename().string().rfind("contactplan_io_test_tmp_", 0), 0u);
    WriteFileAtomically((path / "sub" / "file.txt").string(), "x");
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace contactplan::io
