// `contactplan conic`: exit 0 solved, 1 not solved, 2 bad input with file and line; --json fields.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "apps/test/cli_runner.h"

namespace {

namespace fs = std::filesystem;

using contactplan::cli::test::CliRun;
using contactplan::cli::test::RunCli;

// min x s.t. [[x, 1], [1, x]] ⪰ 0: the optimum is x = 1 (the matrix's eigenvalues are x ± 1).
const char* const kTinySdp =
    "1\n"
    "1\n"
    "2\n"
    "1.0\n"
    "0 1 1 2 -1.0\n"
    "1 1 1 1 1.0\n"
    "1 1 2 2 1.0\n";

class CliConicTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = contactplan::cli::test::MakeTestDirectory("contactplan_cli_conic_test");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  std::filesystem::path dir_;
};

TEST_F(CliConicTest, SolvesASdpaFileAndPrintsTheDocumentedJson) {
  const CliRun run = RunCli("conic --json " + Write("tiny.dat-s", kTinySdp));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json j = nlohmann::json::parse(run.output);
  EXPECT_EQ(j.at("status"), "solved");
  EXPECT_NEAR(j.at("primal_objective").get<double>(), 1.0, 1e-7);
  EXPECT_NEAR(j.at("dual_objective").get<double>(), 1.0, 1e-7);
  EXPECT_LE(j.at("gap").get<double>(), 1e-7);
  EXPECT_GE(j.at("iterations").get<int>(), 1);
  EXPECT_GE(j.at("time_s").get<double>(), 0.0);
  EXPECT_EQ(j.size(), 6u);
}

TEST_F(CliConicTest, TextOutputNamesStatusObjectivesGapIterationsAndTime) {
  const CliRun run = RunCli("conic --tol 1e-9 --max-iter 50 " + Write("tiny.dat-s", kTinySdp));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* word : {"status      solved", "primal", "dual", "gap", "iterations", "time"}) {
    EXPECT_NE(run.output.find(word), std::string::npos) << word << " in\n" << run.output;
  }
}

TEST_F(CliConicTest, VerbosePrintsOneLinePerIterationEndingAtTheOptimum) {
  const std::string file = Write("tiny.dat-s", kTinySdp);
  const CliRun quiet = RunCli("conic " + file);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("iter "), std::string::npos) << quiet.output;
  const CliRun run = RunCli("conic --verbose " + file);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const size_t header = run.output.find("iter ");
  ASSERT_NE(header, std::string::npos) << run.output;
  // Lines "k primal dual gap pres dres tau/kappa step" after the header, k = 0, 1, …
  std::istringstream lines(run.output.substr(header));
  std::string line;
  std::getline(lines, line);
  int count = 0, last = -1;
  double primal = 0.0, dual = 0.0;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    int k;
    if (!(fields >> k >> primal >> dual)) break;
    EXPECT_EQ(k, last + 1) << line;
    last = k;
    ++count;
  }
  const size_t at = run.output.find("iterations  ");
  ASSERT_NE(at, std::string::npos) << run.output;
  const int iterations = std::stoi(run.output.substr(at + 12));
  EXPECT_EQ(count, iterations + 1) << run.output;  // The starting point is line 0.
  // The last line is at the optimum x = 1 of min x s.t. [[x, 1], [1, x]] ⪰ 0.
  EXPECT_NEAR(primal, 1.0, 1e-6);
  EXPECT_NEAR(dual, 1.0, 1e-6);
}

TEST_F(CliConicTest, InfeasibleJsonProblemExitsOne) {
  // x ≤ −1 and x ≥ 0 (rows: s = −1 − x ≥ 0, s = x ≥ 0).
  const CliRun run =
      RunCli("conic --json " +
             Write("infeasible.json",
                   "{\"c\": [1], \"A\": {\"rows\": [0, 1], \"cols\": [0, 0], \"values\": [1, -1]},"
                   " \"b\": [-1, 0], \"cones\": {\"nonnegative\": 2}}\n"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_EQ(nlohmann::json::parse(run.output).at("status"), "primal_infeasible");
}

TEST_F(CliConicTest, MalformedFilesExitTwoNamingFileAndLine) {
  struct Case {
    const char* name;
    std::string text;
    std::string location;  // "FILE:LINE" suffix expected in the message.
  };
  const Case cases[] = {
      {"truncated.dat-s", "1\n1\n", "truncated.dat-s:2:"},
      {"counts.dat-s", "1\n2\n2\n1.0\n", "counts.dat-s:3:"},
      {"asymmetric.dat-s", std::string(kTinySdp) + "0 1 2 1 -2.0\n", "asymmetric.dat-s:8:"},
      {"nan.dat-s", "1\n1\n2\nnan\n", "nan.dat-s:4:"},
      {"bad.json", "{\"c\": [1],\n \"b\": [1,, 2]}\n", "bad.json:2:"},
  };
  for (const Case& c : cases) {
    const CliRun run = RunCli("conic " + Write(c.name, c.text));
    EXPECT_EQ(run.exit_code, 2) << c.name << "\n" << run.output;
    EXPECT_NE(run.output.find(c.location), std::string::npos) << c.name << "\n" << run.output;
  }
}

TEST_F(CliConicTest, BadArgumentsExitTwo) {
  EXPECT_EQ(RunCli("conic " + Write("problem.txt", "")).exit_code, 2);
  EXPECT_EQ(RunCli("conic " + (dir_ / "missing.json").string()).exit_code, 2);
  EXPECT_EQ(RunCli("conic --tol -1 " + Write("tiny.dat-s", kTinySdp)).exit_code, 2);
  EXPECT_EQ(RunCli("conic --max-iter 0 " + Write("tiny.dat-s", kTinySdp)).exit_code, 2);
  EXPECT_EQ(RunCli("bench conic --sdplib " + (dir_ / "missing").string()).exit_code, 2);
}

// A malformed problem or published value is bad input naming the file, and the benchmark's
// temporary directory is removed on that path too (TMPDIR points it into the test's directory).
TEST_F(CliConicTest, BenchConicBadSdplibFilesExitTwoAndLeaveNoTemporaryFiles) {
  const fs::path sdplib = dir_ / "sdplib", tmp = dir_ / "tmp";
  fs::create_directories(sdplib);
  fs::create_directories(tmp);
  const std::string env = "TMPDIR=" + tmp.string() + " ";
  std::ofstream(sdplib / "optimal_values.tsv") << "name\tm\tn\toptimal\ntiny\t1\t2\tabc\n";
  std::ofstream(sdplib / "tiny.dat-s") << kTinySdp;
  CliRun run = RunCli("bench conic --sdplib " + sdplib.string(), env);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("optimal_values.tsv:2:"), std::string::npos) << run.output;

  // Published outcomes may be infeasibility (SDPLIB's infp1, infd1): the error is the problem's.
  std::ofstream(sdplib / "optimal_values.tsv")
      << "name\tm\tn\toptimal\ntiny\t1\t2\t1.0\ninfd1\t10\t30\tdual infeasible\n"
      << "infp1\t10\t30\tprimal infeasible\n";
  std::ofstream(sdplib / "tiny.dat-s") << "1\n1\n";
  run = RunCli("bench conic --sdplib " + sdplib.string(), env);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("tiny.dat-s:2:"), std::string::npos) << run.output;
  EXPECT_TRUE(fs::is_empty(tmp)) << "left in " << tmp;
}

}  // namespace
