// The CLI's exit-code contract: 0 success, 2 bad input with a message naming the file and field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "apps/test/cli_runner.h"

namespace {

using contactplan::cli::test::CliRun;
using contactplan::cli::test::RunCli;

using contactplan::cli::test::SourceDir;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = contactplan::cli::test::MakeTestDirectory("contactplan_cli_test");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A copy of tasks/planar_hand_ball.yaml with `from` replaced by `to`, pointing at the repo model.
  std::string TaskWith(const std::string& from, const std::string& to) {
    std::ifstream in(SourceDir() + "/tasks/planar_hand_ball.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t model = text.find("../models/");
    EXPECT_NE(model, std::string::npos);
    text.replace(model, 3, SourceDir() + "/");
    if (!from.empty()) {
      const size_t at = text.find(from);
      EXPECT_NE(at, std::string::npos) << "task has no '" << from << "'";
      if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    const std::string path = (dir_ / "task.yaml").string();
    std::ofstream(path) << text;
    return path;
  }

  void ExpectBadInput(const std::string& args, const std::string& must_mention) {
    const CliRun run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.output;
    EXPECT_NE(run.output.find(must_mention), std::string::npos)
        << "message does not mention '" << must_mention << "':\n"
        << run.output;
  }

  std::filesystem::path dir_;
};

TEST_F(CliTest, VersionAndHelpExitZero) {
  EXPECT_EQ(RunCli("--version").exit_code, 0);
  const CliRun help = RunCli("info --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--set"), std::string::npos);
}

TEST_F(CliTest, InfoOnEveryShippedTaskSucceeds) {
  for (const auto& entry : std::filesystem::directory_iterator(SourceDir() + "/tasks")) {
    if (entry.path().extension() != ".yaml") continue;
    const CliRun run = RunCli("info " + entry.path().string());
    EXPECT_EQ(run.exit_code, 0) << entry.path() << "\n" << run.output;
    EXPECT_NE(run.output.find("dofs"), std::string::npos) << run.output;
  }
}

TEST_F(CliTest, BadInputExitsTwoNamingTheField) {
  ExpectBadInput("info " + (dir_ / "absent.yaml").string(), "absent.yaml");
  ExpectBadInput("info " + TaskWith("h: ", "h: -"), "sim.h");
  ExpectBadInput("info " + TaskWith("stiffness: [", "stiffness: [-"), "robot.stiffness");
  ExpectBadInput("info " + TaskWith("", "") +
                     " --set objects=[cube] --set 'start.objects={cube: [0, 0.25, 0]}'"
                     " --set goal.object=cube",
                 "objects[0]");
  ExpectBadInput("info " + TaskWith("objects:", "objects: {\n"), "task.yaml");
  ExpectBadInput("info " + TaskWith("", "") + " --set sim.h=.nan", "sim.h");
  ExpectBadInput("info " + TaskWith("", "") + " --set contact.detection_distance=-1",
                 "contact.detection_distance");
  ExpectBadInput("info " + TaskWith("", "") + " --set start.q_r=[0]", "start.q_r");
  ExpectBadInput("info " + TaskWith("", "") + " --set robot.joints=[nosuchjoint,a,b,c]",
                 "nosuchjoint");
  ExpectBadInput("info " + TaskWith("", "") + " --no-such-flag", "no-such-flag");
}

TEST_F(CliTest, SimWritesATrajectoryWhoseStepsChainAndRejectsBadVectors) {
  const std::string task = TaskWith("", "");
  const std::string out = (dir_ / "traj.json").string();
  const CliRun run = RunCli("sim " + task + " --steps 3 --derivatives --json --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // One JSON object per step on stdout, each with its state, command, impulses and derivatives.
  int objects = 0;
  for (size_t at = run.output.find("{\"A\""); at != std::string::npos;
       at = run.output.find("{\"A\"", at + 1)) {
    ++objects;
  }
  EXPECT_EQ(objects, 3) << run.output;
  for (const char* key :
       {"\"q\"", "\"u\"", "\"q_next\"", "\"lambda\"", "\"status\"", "\"B\"", "\"dlambda_du\""}) {
    EXPECT_NE(run.output.find(key), std::string::npos) << key;
  }
  EXPECT_TRUE(std::filesystem::exists(out));

  ExpectBadInput("sim " + task + " --q0 \"0 0\"", "--q0");
  ExpectBadInput("sim " + task + " --u \"0 nan 0 0\"", "--u");
  ExpectBadInput("sim " + task + " --u \"0 0 0\"", "--u");
  ExpectBadInput("sim " + task + " --set sim.kappa=0", "sim.kappa");
  ExpectBadInput("sim " + task + " --steps 0", "--steps");
  ExpectBadInput("sim " + task + " --steps 2000000000", "--steps");
  ExpectBadInput("sim " + task + " --out " + dir_.string(), "--out");
  const std::string csv = (dir_ / "u.csv").string();
  std::ofstream(csv) << "u0,u1,u2,u3\n0,0,0,0\n0,0,zero,0\n";
  const CliRun bad_csv = RunCli("sim " + task + " --inputs " + csv);
  EXPECT_EQ(bad_csv.exit_code, 2) << bad_csv.output;
  EXPECT_NE(bad_csv.output.find("u.csv:3"), std::string::npos) << bad_csv.output;
  // A first line with a bad number is a data row, not a header.
  for (const char* first : {"nan,0,0,0", "0.1x,0,0,0", "1e999,0,0,0"}) {
    std::ofstream(csv) << first << "\n0,0,0,0\n";
    const CliRun bad_first = RunCli("sim " + task + " --inputs " + csv);
    EXPECT_EQ(bad_first.exit_code, 2) << first << ": " << bad_first.output;
    EXPECT_NE(bad_first.output.find("u.csv:1"), std::string::npos) << bad_first.output;
  }
}

TEST_F(CliTest, MalformedModelXmlExitsTwoNamingTheModelFile) {
  const std::string xml = (dir_ / "broken.xml").string();
  std::ofstream(xml) << "<mujoco><worldbody><geom type=\"sphere\" size=\"0.1\"></worldbody>";
  const std::string task = (dir_ / "broken.yaml").string();
  std::ofstream(task) << "model: broken.xml\nrobot: {joints: [j], stiffness: 1}\nobjects: [b]\n";
  ExpectBadInput("info " + task, "broken.xml");
}

// The smoothed cases time the smoothed step whatever the task's sim.mode (here overridden).
TEST_F(CliTest, BenchSimCasesKeepTheirModeUnderASimModeOverride) {
  const auto newton_iterations = [](const std::string& extra) {
    const CliRun run = RunCli("bench sim --scene planar_hand_ball --seconds 0.001 --json" + extra);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    const nlohmann::json j = nlohmann::json::parse(run.output.substr(run.output.find('{')));
    for (const nlohmann::json& row : j.at("rows")) {
      if (row.at("case") == "smoothed_step" && row.at("state") == "start") {
        return row.at("newton_iterations").get<int>();
      }
    }
    ADD_FAILURE() << "no smoothed_step row";
    return -1;
  };
  const int smoothed = newton_iterations(" --set sim.mode=smoothed");
  EXPECT_GT(smoothed, 0);
  EXPECT_EQ(newton_iterations(" --set sim.mode=exact"), smoothed);
}

TEST_F(CliTest, BenchSimTimesTheStartAndAPressedState) {
  const CliRun run = RunCli("bench sim --scene planar_hand_ball --seconds 0.001 --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json j = nlohmann::json::parse(run.output.substr(run.output.find('{')));
  std::set<std::pair<std::string, std::string>> cases;
  int pressed_contacts = -1;
  for (const nlohmann::json& row : j.at("rows")) {
    EXPECT_EQ(row.at("scene"), "planar_hand_ball");
    EXPECT_GT(row.at("median_us").get<double>(), 0.0);
    cases.insert({row.at("state").get<std::string>(), row.at("case").get<std::string>()});
    if (row.at("state") == "pressed" && row.at("case") == "mujoco_step") {
      pressed_contacts = row.at("mujoco_contacts").get<int>();
    }
  }
  for (const char* state : {"start", "pressed"}) {
    for (const char* name : {"smoothed_step_derivatives", "smoothed_step_derivatives_warm",
                             "mujoco_step", "mujoco_transition_fd"}) {
      EXPECT_TRUE(cases.count({state, name})) << state << " " << name;
    }
  }
  // The squeeze closes the fingers on the ball: MuJoCo has contacts to resolve there.
  EXPECT_GE(pressed_contacts, 1);
  const nlohmann::json& pressed = j.at("ratios").at(0).at("pressed");
  for (const char* ratio : {"smoothed_step_derivatives_warm_over_mujoco_step",
                            "transition_fd_over_smoothed_step_derivatives",
                            "transition_fd_over_smoothed_step_derivatives_warm"}) {
    EXPECT_GT(pressed.at(ratio).get<double>(), 0.0) << ratio;
  }
  ExpectBadInput("bench sim --scene planar_hand_ball --set sim.kappa=0", "sim.kappa");
}

}  // namespace
