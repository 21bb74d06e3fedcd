// `contactplan plan`: exit 0 when MuJoCo validates the plan, 1 with the achieved error when it does
// not, and a versioned result.json either way, with the playback page and the plots beside it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/test/cli_runner.h"

namespace {

// The JSON object that starts at the first line of `output` beginning with "{".
nlohmann::json FirstJsonLine(const std::string& output) {
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty() && line[0] == '{') return nlohmann::json::parse(line);
  }
  return nullptr;
}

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
    return contactplan::cli::test::SourceDir() + "/tasks/" + name + ".yaml";
  }
  std::filesystem::path dir_;
};

TEST_F(CliPlanTest, ReachedGoalExitsZero) {
  EXPECT_EQ(
      RunCliExitCode("plan " + Task("planar_pusher_box") + " --planner mpc --out " + dir_.string()),
      0);
  const nlohmann::json result = Result();
  EXPECT_EQ(result["format"], "contactplan.result");
  EXPECT_EQ(result["version"], 2);
  EXPECT_TRUE(result["validation"]["success"].get<bool>());
  EXPECT_LE(result["validation"]["position_error_m"].get<double>(), 0.01);
  EXPECT_EQ(result["inputs"].size() + 1, result["states"].size());
  for (const char* file : {"plan.html", "cost.svg", "error.svg", "plan.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / file)) << file;
  }
}

TEST_F(CliPlanTest, ResultHasOneFrameAndContactListPerPredictedState) {
  // Exit 0 or 1 (MuJoCo's verdict on the open-loop plan): a result either way.
  EXPECT_LE(RunCliExitCode("plan " + Task("planar_pusher_box") +
                           " --planner trajopt --no-html --no-plots --out " + dir_.string()),
            1);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "plan.html"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "cost.svg"));
  const nlohmann::json result = Result();
  const nlohmann::json& frames = result["frames"];
  EXPECT_EQ(frames["bodies"], nlohmann::json({"world", "pusher", "box"}));
  EXPECT_EQ(frames["robot_bodies"], nlohmann::json({"pusher"}));
  ASSERT_EQ(frames["predicted"].size(), result["object"]["predicted"].size());
  ASSERT_EQ(frames["executed"].size(), result["object"]["executed"].size());
  ASSERT_EQ(result["contacts"].size(), frames["predicted"].size());
  const double h = result["h"].get<double>();
  const size_t K = result["inputs"].size();
  for (size_t k = 0; k < frames["predicted"].size(); ++k) {
    const nlohmann::json& frame = frames["predicted"][k];
    EXPECT_NEAR(frame["t"].get<double>(), k * h, 1e-12);
    // The box's pose is its planar coordinates (x, y, θ) at z = 0.025 (the body's offset).
    const nlohmann::json& box = frame["poses"][2];
    const nlohmann::json& q_box = result["object"]["predicted"][k];
    EXPECT_NEAR(box[0].get<double>(), q_box[0].get<double>(), 1e-12);
    EXPECT_NEAR(box[1].get<double>(), q_box[1].get<double>(), 1e-12);
    EXPECT_NEAR(box[2].get<double>(), 0.025, 1e-12);
    EXPECT_NEAR(2 * std::atan2(box[6].get<double>(), box[3].get<double>()), q_box[2].get<double>(),
                1e-12);
  }
  EXPECT_NEAR(frames["executed"].back()["t"].get<double>(),
              K * h + result["validation"]["settle_time_s"].get<double>(), 1e-12);
  // The pusher starts 5 mm from the box's −x face: one contact, normal +x, pushing the box +x.
  const nlohmann::json& first = result["contacts"][0]["contacts"];
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0]["geoms"], nlohmann::json({"pusher", "box"}));
  EXPECT_NEAR(first[0]["phi"].get<double>(), 0.005, 1e-9);
  EXPECT_NEAR(first[0]["normal"][0].get<double>(), 1.0, 1e-9);
  EXPECT_GT(first[0]["impulse"][0].get<double>(), 0.0);
  EXPECT_EQ(result["object"]["errors"]["executed"]["t"].size(), frames["executed"].size());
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
  EXPECT_EQ(
      RunCliExitCode("plan " + Task("planar_pusher_box") + " --set planner.solver_tolerance=0"), 2);
  EXPECT_EQ(RunCliExitCode("plan " + Task("planar_pusher_box") + " --set planner.warm_start=7"), 2);
}

TEST_F(CliPlanTest, RunWithoutIterationsWritesThePlots) {
  // The box starts on the goal: MPC holds it at the first observation, no trust-region iteration.
  const contactplan::cli::test::CliRun run = contactplan::cli::test::RunCli(
      "plan " + Task("planar_pusher_box") +
      " --set goal.position=[0,0] --set planner.goal_hold_steps=1 --seed 4 --settle 60 --out " +
      dir_.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json result = Result();
  EXPECT_TRUE(result["iterations"].empty());
  EXPECT_EQ(result["seed"], 4);
  EXPECT_EQ(result["validation"]["settle_time_s"], 60.0);
  std::ifstream in(dir_ / "cost.svg");
  const std::string cost((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(cost.find("no trust-region iterations"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "error.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "plan.svg"));
}

TEST_F(CliPlanTest, SettleAndSeedOutOfRangeAreBadInput) {
  // On the goal from the start, so that a run that wrongly goes ahead ends at once.
  const std::string plan = "plan " + Task("planar_pusher_box") +
                           " --set goal.position=[0,0] --set planner.goal_hold_steps=1 --no-html "
                           "--no-plots --out " +
                           dir_.string();
  for (const char* settle : {"inf", "1e30", "60.5", "-1"}) {
    const contactplan::cli::test::CliRun run =
        contactplan::cli::test::RunCli(plan + " --settle " + settle);
    EXPECT_EQ(run.exit_code, 2) << settle << ": " << run.output;
    EXPECT_NE(run.output.find("--settle"), std::string::npos) << run.output;
  }
  const contactplan::cli::test::CliRun run = contactplan::cli::test::RunCli(plan + " --seed -3");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--seed"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "result.json"));
}

TEST(CliBenchMpcTest, EachGoalsRepeatCommandGivesTheSameRun) {
  // On the CQDC plant, so that the plant and the MuJoCo verdicts are separate numbers; --runs-out
  // into a directory that does not exist yet.
  const std::filesystem::path dir =
      contactplan::cli::test::MakeTestDirectory("contactplan_cli_bench");
  const std::filesystem::path runs_path = dir / "new" / "runs.json";
  const contactplan::cli::test::CliRun bench = contactplan::cli::test::RunCli(
      "bench mpc --task planar_hand_ball --goals 2 --seed 5 --model motion_set --plant cqdc "
      "--json --runs-out " +
      runs_path.string());
  ASSERT_EQ(bench.exit_code, 0) << bench.output;
  std::ifstream runs_file(runs_path);
  const nlohmann::json runs_json = nlohmann::json::parse(runs_file, nullptr, false);
  ASSERT_TRUE(runs_json.is_object()) << runs_path;
  const nlohmann::json& runs = runs_json["runs"];
  ASSERT_TRUE(runs.is_array() && runs.size() == 2u) << runs_json.dump();
  EXPECT_EQ(runs_json["seed"], 5);
  EXPECT_EQ(runs_json["plant"], "cqdc");
  const nlohmann::json row = FirstJsonLine(bench.output);
  ASSERT_TRUE(row.is_object()) << bench.output;
  EXPECT_EQ(row["plant"], "cqdc");
  EXPECT_EQ(row["task"], "planar_hand_ball");
  EXPECT_EQ(row["goal_set"], "planar_hand_ball");
  struct Goal {
    bool success;
    double position_m, orientation_deg;
    std::string status, repeat;
  };
  std::vector<Goal> goals;
  std::istringstream lines(bench.output);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t outcome = line.find(": goal ");
    if (line.rfind("bench mpc motion_set", 0) == 0 && outcome != std::string::npos) {
      Goal goal;
      goal.success = line.find(" success (") != std::string::npos;
      const size_t open = line.find('(');
      goal.position_m = std::stod(line.substr(open + 1));
      goal.orientation_deg = std::stod(line.substr(line.find(" m, ", open) + 4));
      const size_t status = line.find("plant: ") + 7;
      goal.status = line.substr(status, line.find(' ', status) - status);
      goals.push_back(goal);
    }
    const std::string prefix = "  repeat: contactplan ";
    if (line.rfind(prefix, 0) == 0 && !goals.empty())
      goals.back().repeat = line.substr(prefix.size());
  }
  ASSERT_EQ(goals.size(), 2u) << bench.output;
  int successes = 0, reached = 0;
  for (size_t i = 0; i < goals.size(); ++i) {
    const Goal& goal = goals[i];
    ASSERT_FALSE(goal.repeat.empty()) << bench.output;
    const contactplan::cli::test::CliRun run =
        contactplan::cli::test::RunCli(goal.repeat + " --json");
    EXPECT_EQ(run.exit_code, goal.success ? 0 : 1) << run.output;
    const nlohmann::json result = FirstJsonLine(run.output);
    ASSERT_TRUE(result.is_object()) << run.output;
    // The runs file agrees with the goal line and with the repeated run, whose start state and
    // goal give the goal's distance from the start (planar ball: x, y, θ first).
    const nlohmann::json& record = runs[i];
    EXPECT_EQ(record["goal"], static_cast<int>(i));
    EXPECT_EQ(record["model"], "motion_set");
    EXPECT_EQ(record["success"].get<bool>(), goal.success);
    EXPECT_EQ(record["mpc_status"], goal.status);
    EXPECT_EQ(record["mpc_steps"].get<size_t>(), result["mpc_steps"].size());
    EXPECT_DOUBLE_EQ(record["position_error_m"].get<double>(),
                     result["validation"]["position_error_m"].get<double>());
    EXPECT_DOUBLE_EQ(record["orientation_error_deg"].get<double>(),
                     result["validation"]["orientation_error_deg"].get<double>());
    const std::vector<double> q0 = result["states"][0].get<std::vector<double>>();
    const std::vector<double> target = result["object"]["target"].get<std::vector<double>>();
    const double pi = std::acos(-1.0);
    const double yaw = std::remainder(target[2] - q0[2], 2.0 * pi);
    EXPECT_NEAR(record["start_position_error_m"].get<double>(),
                std::hypot(target[0] - q0[0], target[1] - q0[1]), 1e-12);
    EXPECT_NEAR(record["start_orientation_error_deg"].get<double>(), std::abs(yaw) * 180.0 / pi,
                1e-9);
    EXPECT_EQ(result["plant"], "cqdc");
    EXPECT_EQ(result["status"], goal.status);
    EXPECT_EQ(result["validation"]["success"].get<bool>(), goal.success);
    // The goal line prints six significant digits.
    EXPECT_NEAR(result["validation"]["position_error_m"].get<double>(), goal.position_m,
                1e-5 * goal.position_m + 1e-12);
    EXPECT_NEAR(result["validation"]["orientation_error_deg"].get<double>(), goal.orientation_deg,
                1e-5 * goal.orientation_deg + 1e-12);
    successes += goal.success ? 1 : 0;
    reached += goal.status == "goal_reached" ? 1 : 0;
  }
  EXPECT_DOUBLE_EQ(row["success_rate"].get<double>(), successes / 2.0);
  EXPECT_DOUBLE_EQ(row["plant_success_rate"].get<double>(), reached / 2.0);
  std::filesystem::remove_all(dir);
}

// The runs file's distance of each goal from the start, against the start state and the target of
// the run its repeat command gives: a planar pose (position and yaw) and a free ball (position and
// quaternion, two MPC steps only).
TEST(CliBenchMpcTest, RunsFileGivesEachGoalsDistanceFromTheStart) {
  const std::filesystem::path dir =
      contactplan::cli::test::MakeTestDirectory("contactplan_cli_bench");
  const double pi = std::acos(-1.0);
  for (const std::string set : {"planar_pusher_box", "allegro_hand_ball_tilted"}) {
    const std::filesystem::path runs_path = dir / (set + ".json");
    const contactplan::cli::test::CliRun bench = contactplan::cli::test::RunCli(
        "bench mpc --task " + set +
        " --goals 2 --seed 3 --model motion_set --plant cqdc --set planner.steps=2 --runs-out " +
        runs_path.string());
    ASSERT_EQ(bench.exit_code, 0) << bench.output;
    std::ifstream runs_file(runs_path);
    const nlohmann::json runs = nlohmann::json::parse(runs_file, nullptr, false)["runs"];
    ASSERT_TRUE(runs.is_array() && runs.size() == 2u) << set;
    std::vector<std::string> repeats;
    std::istringstream lines(bench.output);
    std::string line;
    const std::string prefix = "  repeat: contactplan ";
    while (std::getline(lines, line)) {
      if (line.rfind(prefix, 0) == 0) repeats.push_back(line.substr(prefix.size()));
    }
    ASSERT_EQ(repeats.size(), 2u) << bench.output;
    for (size_t i = 0; i < 2; ++i) {
      for (const nlohmann::json& o : runs[i]["goal_overrides"]) {
        EXPECT_NE(repeats[i].find("'" + o.get<std::string>() + "'"), std::string::npos)
            << o << " not in " << repeats[i];
      }
      const contactplan::cli::test::CliRun run =
          contactplan::cli::test::RunCli(repeats[i] + " --json");
      const nlohmann::json result = FirstJsonLine(run.output);
      ASSERT_TRUE(result.is_object()) << run.output;
      const std::vector<double> q0 = result["states"][0].get<std::vector<double>>();
      const std::vector<double> target = result["object"]["target"].get<std::vector<double>>();
      double position = 0.0, orientation = 0.0;
      if (target.size() == 3) {  // x, y, θ.
        position = std::hypot(target[0] - q0[0], target[1] - q0[1]);
        orientation = std::abs(std::remainder(target[2] - q0[2], 2.0 * pi));
      } else {  // p, then the quaternion w first: the angle 2 acos |⟨q_goal, q_0⟩|.
        ASSERT_EQ(target.size(), 7u);
        position = std::sqrt(std::pow(target[0] - q0[0], 2) + std::pow(target[1] - q0[1], 2) +
                             std::pow(target[2] - q0[2], 2));
        double dot = 0.0;
        for (int k = 3; k < 7; ++k) dot += target[k] * q0[k];
        orientation = 2.0 * std::acos(std::min(1.0, std::abs(dot)));
      }
      EXPECT_NEAR(runs[i]["start_position_error_m"].get<double>(), position, 1e-12) << set;
      EXPECT_NEAR(runs[i]["start_orientation_error_deg"].get<double>(), orientation * 180.0 / pi,
                  1e-6)
          << set;
      EXPECT_GT(runs[i]["start_orientation_error_deg"].get<double>(), 0.0) << set;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(CliBenchMpcTest, UnwritableRunsFileIsBadInputBeforeAnyRun) {
  const std::filesystem::path dir =
      contactplan::cli::test::MakeTestDirectory("contactplan_cli_bench");
  const std::filesystem::path blocker = dir / "file";
  std::ofstream(blocker) << "not a directory\n";
  // A directory, and a file where a directory should be (a read-only directory is not tried:
  // the tests may run as root, whom access(2) lets write anywhere).
  for (const std::filesystem::path& path : {dir, blocker / "runs.json"}) {
    const contactplan::cli::test::CliRun run = contactplan::cli::test::RunCli(
        "bench mpc --task planar_hand_ball --goals 1 --runs-out " + path.string());
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("--runs-out"), std::string::npos) << run.output;
    EXPECT_EQ(run.output.find("bench mpc motion_set: goal"), std::string::npos) << run.output;
  }
  // A path that names a directory ("new/") is refused before any directory is made.
  const contactplan::cli::test::CliRun slash = contactplan::cli::test::RunCli(
      "bench mpc --task planar_hand_ball --goals 1 --runs-out " + (dir / "new").string() + "/");
  EXPECT_EQ(slash.exit_code, 2) << slash.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "new"));
  // Other bad input is reported first, and the runs file's directory is not made for it.
  const contactplan::cli::test::CliRun bad_model = contactplan::cli::test::RunCli(
      "bench mpc --task planar_hand_ball --goals 1 --model taylor --runs-out " +
      (dir / "new" / "runs.json").string());
  EXPECT_EQ(bad_model.exit_code, 2) << bad_model.output;
  EXPECT_NE(bad_model.output.find("--model"), std::string::npos) << bad_model.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "new"));
  std::filesystem::remove_all(dir);
}

TEST(CliBenchMpcTest, UnknownPlantOrModelIsBadInput) {
  EXPECT_EQ(RunCliExitCode("bench mpc --task planar_hand_ball --goals 1 --plant drake"), 2);
  EXPECT_EQ(RunCliExitCode("bench mpc --task planar_hand_ball --goals 1 --model taylor"), 2);
}

TEST(CliBenchMpcTest, UnreadableOrMalformedGoalSetIsBadInputNamingTheFile) {
  const std::filesystem::path dir =
      contactplan::cli::test::MakeTestDirectory("contactplan_cli_bench");
  const contactplan::cli::test::CliRun directory =
      contactplan::cli::test::RunCli("bench mpc --task " + dir.string() + " --goals 1");
  EXPECT_EQ(directory.exit_code, 2) << directory.output;
  EXPECT_NE(directory.output.find(dir.string()), std::string::npos) << directory.output;
  const std::string set = (dir / "set.yaml").string();
  std::ofstream(set) << "task: " << contactplan::cli::test::SourceDir()
                     << "/tasks/planar_pusher_box.yaml\ngenerator: {a: 1}\n";
  const contactplan::cli::test::CliRun malformed =
      contactplan::cli::test::RunCli("bench mpc --task " + set + " --goals 1");
  EXPECT_EQ(malformed.exit_code, 2) << malformed.output;
  EXPECT_NE(malformed.output.find(set), std::string::npos) << malformed.output;
  EXPECT_NE(malformed.output.find("generator"), std::string::npos) << malformed.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
