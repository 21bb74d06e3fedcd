// apps/test/cli_runner.h — runs the contactplan CLI (path CONTACTPLAN_CLI, set by CMake) for the
// CLI tests, and gives each test its own temporary directory.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "contactplan/testing/source_dir.h"

namespace contactplan::cli::test {

struct CliRun {
  int exit_code;
  std::string output;  // stdout and stderr together.
};

// Runs `contactplan ARGS` through the shell (arguments are shell words), with the environment
// assignments `env` ("NAME=value ...", may be empty) in front.
inline CliRun RunCli(const std::string& args, const std::string& env = "") {
  const std::string command = env + std::string(CONTACTPLAN_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  std::string output;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

using contactplan::testing::SourceDir;

// A fresh directory under the system's temporary directory, named after `prefix`, the process and
// the running test.
inline std::filesystem::path MakeTestDirectory(const std::string& prefix) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (prefix + "_" + std::to_string(::getpid()) + "_" +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace contactplan::cli::test
