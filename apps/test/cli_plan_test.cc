// `contactplan plan`: exit 0 when MuJoCo validates the plan, 1 with the achieved error when it does
// not, and a versioned result.json either way.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/test/cli_runner.h"

namespace {

// Exit code of `contactplan ARGS` (its output is not needed here).
int RunCliExitCode(const std::string& args) {
  return contactplan::cli::test::RunCli(args).exit_code;
}

class CliPlanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = contactplan::cli::test::MakeTestDirectory("contactplan_cli_plan_test");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  nlohmann::json Result() const {
    std::ifstream in(dir_ / "result.json");
    return nlohmann::json::parse(in);
  }
  std::string Task(const std::string& name) const {
    return std::string(std::getenv("CONTACTPLAN_SOURCE_DIR")) + "/tasks/" + name + ".yaml";
  }
  std::filesystem::path dir_;
};

TEST_F(CliPlanTest, ReachedGoalExitsZero) {
  EXPECT_EQ(
      RunCliExitCode("plan " + Task("planar_pusher_box") + " --planner mpc --out " + dir_.string()),
      0);
  const nlohmann::json result = Result();
  EXPECT_EQ(result["format"], "contactplan.result");
  EXPECT_EQ(result["version"], 1);
  EXPECT_TRUE(result["validation"]["success"].get<bool>());
  EXPECT_LE(result["validation"]["position_error_m"].get<double>(), 0.01);
  EXPECT_EQ(result["inputs"].size() + 1, result["states"].size());
}

TEST_F(CliPlanTest, UnreachableGoalExitsOneWithTheAchievedError) {
  // Beyond the pusher's joint range (x ≤ 0.6): the box centre cannot pass x ≈ 0.665.
  EXPECT_EQ(
      RunCliExitCode("plan " + Task("planar_pusher_box") +
                     " --planner mpc --set goal.position=[1.0,0] --set planner.steps=5 --out " +
                     dir_.string()),
      1);
  const nlohmann::json result = Result();
  EXPECT_FALSE(result["validation"]["success"].get<bool>());
  EXPECT_GT(result["validation"]["position_error_m"].get<double>(), 0.3);
  EXPECT_EQ(result["status"], "max_steps");
  EXPECT_EQ(result["inputs"].size(), 5u);
}

TEST_F(CliPlanTest, UnknownPlannerOptionIsBadInput) {
  EXPECT_EQ(RunCliExitCode("plan " + Task("planar_pusher_box") + " --set planner.horizn=3"), 2);
  EXPECT_EQ(RunCliExitCode("plan " + Task("planar_pusher_box") + " --planner rrt"), 2);
}

}  // namespace
