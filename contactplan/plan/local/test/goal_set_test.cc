// Goal sets (tasks/goals/*.yaml): every shipped set parses and draws goals inside its stated
// ranges, the draws are reproducible per (seed, index), and malformed files are errors that name
// the file, the field and the line.
#include "contactplan/plan/local/goal_set.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/plan/local/planner_options.h"
#include "contactplan/plan/local/test/plan_test_util.h"

namespace contactplan::plan {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

// The task of `set` with its overrides followed by `extra`.
model::TaskSpec Task(const GoalSet& set, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> overrides = set.task_overrides;
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return model::ParseTaskFile(set.task_file, overrides);
}

std::vector<std::string> GoalSetFiles() {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(SourceDir() + "/tasks/goals")) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  }
  return files;
}

TEST(GoalSet, EveryShippedSetDrawsGoalsInsideItsRanges) {
  const std::vector<std::string> files = GoalSetFiles();
  ASSERT_GE(files.size(), 4u);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const GoalSet set = ParseGoalSet(file);
    const auto model = model::Model::Load(Task(set));
    const std::string body = model->task().goal->object;
    const model::ObjectInfo& object = *model->FindObject(body);
    const Eigen::VectorXd start = model->q_start().segment(object.q_index, object.nq);
    for (int i = 0; i < 20; ++i) {
      // The goal as the task parser reads it back from the overrides.
      const model::GoalSpec goal = *Task(set, GoalOverrides(set, *model, 7, i)).goal;
      ASSERT_TRUE(goal.position.has_value());
      if (set.generator == GoalGenerator::kRotation) {
        ASSERT_TRUE(goal.quaternion.has_value());
        for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ((*goal.position)[k], start[k]);
        const Eigen::Quaterniond q_start(start[3], start[4], start[5], start[6]);
        const Eigen::Quaterniond q_goal((*goal.quaternion)[0], (*goal.quaternion)[1],
                                        (*goal.quaternion)[2], (*goal.quaternion)[3]);
        EXPECT_NEAR(q_goal.norm(), 1.0, 1e-12);
        const double angle_deg = q_start.angularDistance(q_goal) * 180.0 / kPi;
        EXPECT_LE(angle_deg, set.max_angle_deg + 1e-9);
      } else {
        ASSERT_TRUE(goal.yaw.has_value());
        const double distance =
            std::hypot((*goal.position)[0] - start[0], (*goal.position)[1] - start[1]);
        EXPECT_LE(distance, set.position_radius_m + 1e-12);
        if (set.generator == GoalGenerator::kPlanarYaw) {
          EXPECT_EQ(distance, 0.0);
        }
        EXPECT_LE(std::abs(*goal.yaw - start[2]), set.yaw_range_deg * kPi / 180.0 + 1e-12);
      }
    }
  }
}

TEST(GoalSet, GoalsDependOnSeedAndIndexOnly) {
  const GoalSet set = ParseGoalSet(SourceDir() + "/tasks/goals/planar_pusher_box.yaml");
  const auto model = model::Model::Load(Task(set));
  EXPECT_EQ(GoalOverrides(set, *model, 3, 5), GoalOverrides(set, *model, 3, 5));
  EXPECT_NE(GoalOverrides(set, *model, 3, 5), GoalOverrides(set, *model, 4, 5));
  EXPECT_NE(GoalOverrides(set, *model, 3, 5), GoalOverrides(set, *model, 3, 6));
  // The radius of the disk is reached by some goals and not exceeded (20 draws fill it).
  double farthest = 0.0;
  for (int i = 0; i < 20; ++i) {
    const model::GoalSpec goal = *Task(set, GoalOverrides(set, *model, 0, i)).goal;
    farthest = std::max(farthest, std::hypot((*goal.position)[0], (*goal.position)[1]));
  }
  EXPECT_GT(farthest, 0.5 * set.position_radius_m);
}

TEST(GoalSet, TaskOverridesApplyBeforeTheGoal) {
  const GoalSet set = ParseGoalSet(SourceDir() + "/tasks/goals/allegro_hand_ball_tilted.yaml");
  ASSERT_EQ(set.task_overrides.size(), 4u);
  const auto model = model::Model::Load(Task(set));
  // 10 m/s² at 15° from the palm normal (world +z) toward the fingers (world +x).
  EXPECT_NEAR(model->gravity().norm(), 10.0, 1e-12);
  EXPECT_NEAR(std::atan2(model->gravity().x(), -model->gravity().z()), 15.0 * kPi / 180.0, 1e-12);
  // The set's planner options replace the task's; the others are the task's.
  const MpcOptions mpc = ParsePlannerOptions(model->task()).mpc;
  const model::TaskSpec base = model::ParseTaskFile(set.task_file);
  const MpcOptions task_mpc = ParsePlannerOptions(base).mpc;
  EXPECT_EQ(mpc.trajopt.kappa_start, 20000.0);
  EXPECT_NE(task_mpc.trajopt.kappa_start, 20000.0);
  EXPECT_EQ(mpc.trajopt.accept_ratio, 0.01);
  EXPECT_NE(task_mpc.trajopt.accept_ratio, 0.01);
  EXPECT_EQ(mpc.max_steps, 120);
  EXPECT_NE(task_mpc.max_steps, 120);
  EXPECT_EQ(mpc.trajopt.kappa_end, task_mpc.trajopt.kappa_end);
  EXPECT_EQ(mpc.trajopt.max_iterations, task_mpc.trajopt.max_iterations);
  EXPECT_EQ(mpc.trajopt.max_accepted_iterations, task_mpc.trajopt.max_accepted_iterations);
  EXPECT_EQ(base.name, model->task().name);
}

class GoalSetFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("contactplan_goal_set_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Writes `text` as a goal set whose task is the repository's planar_pusher_box.yaml.
  std::string Write(const std::string& text) const {
    const std::string path = (dir_ / "set.yaml").string();
    std::ofstream(path) << "task: " << SourceDir() << "/tasks/planar_pusher_box.yaml\n" << text;
    return path;
  }
  fs::path dir_;
};

TEST_F(GoalSetFileTest, MalformedFieldsNameFileFieldAndLine) {
  struct Case {
    std::string text, field;
    int line;
  };
  const std::vector<Case> cases = {
      {"generator: planar_pose\nradius: 0.3\n", "radius", 3},
      {"generator: spiral\n", "generator", 2},
      {"generator: planar_pose\nposition_radius_m: -0.1\n", "position_radius_m", 3},
      {"generator: planar_pose\nyaw_range_deg: wide\n", "yaw_range_deg", 3},
      {"generator: planar_pose\nyaw_range_deg: 1e308\n", "yaw_range_deg", 3},
      {"generator: planar_yaw\nyaw_range_deg: 181\n", "yaw_range_deg", 3},
      {"generator: rotation\nmax_angle_deg: 200\n", "max_angle_deg", 3},
      {"generator: planar_pose\nposition_radius_m: .inf\n", "position_radius_m", 3},
      {"generator: planar_pose\nset: sim.h=0.05\n", "set", 3},
      {"generator: planar_pose\nset: [sim.h]\n", "set", 3},
      {"generator: {a: 1}\n", "generator", 2},
      {"generator: [planar_pose]\n", "generator", 2},
      {"generator: planar_pose\n? [a, b]\n: 1\n", "file", 3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string path = Write(c.text);
    try {
      ParseGoalSet(path);
      ADD_FAILURE() << "no error";
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.field(), c.field);
      EXPECT_EQ(e.line(), c.line);
    }
  }
}

TEST_F(GoalSetFileTest, ADirectoryIsBadInputNamingIt) {
  try {
    ParseGoalSet(dir_.string());
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.file(), dir_.string());
    EXPECT_EQ(e.field(), "file");
  }
}

TEST_F(GoalSetFileTest, RotationReplacesAYawGoalByAQuaternion) {
  // The Allegro task with its goal given as a yaw instead of a quaternion.
  std::ifstream in(SourceDir() + "/tasks/allegro_hand_ball.yaml");
  std::string task((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t model = task.find("model: ../");
  ASSERT_NE(model, std::string::npos);
  task.replace(model, 10, "model: " + SourceDir() + "/");
  const size_t quaternion = task.find("\n  quaternion: ");
  ASSERT_NE(quaternion, std::string::npos);
  task.replace(quaternion, task.find('\n', quaternion + 1) - quaternion, "\n  yaw: 0.5");
  const std::string task_path = (dir_ / "allegro_yaw.yaml").string();
  std::ofstream(task_path) << task;
  const std::string set_path = (dir_ / "set.yaml").string();
  std::ofstream(set_path) << "task: allegro_yaw.yaml\ngenerator: rotation\nmax_angle_deg: 45\n";

  const GoalSet set = ParseGoalSet(set_path);
  const auto loaded = model::Model::Load(Task(set));
  ASSERT_TRUE(loaded->task().goal->yaw.has_value());
  const model::GoalSpec goal = *Task(set, GoalOverrides(set, *loaded, 0, 0)).goal;
  EXPECT_FALSE(goal.yaw.has_value());
  ASSERT_TRUE(goal.quaternion.has_value());
  // A rotation of at most 45° from the start's orientation, not the task's yaw goal.
  const model::ObjectInfo& object = *loaded->FindObject(goal.object);
  const Eigen::VectorXd start = loaded->q_start().segment(object.q_index, object.nq);
  const Eigen::Quaterniond q_start(start[3], start[4], start[5], start[6]);
  const Eigen::Quaterniond q_goal((*goal.quaternion)[0], (*goal.quaternion)[1],
                                  (*goal.quaternion)[2], (*goal.quaternion)[3]);
  EXPECT_LE(q_start.angularDistance(q_goal) * 180.0 / kPi, 45.0 + 1e-9);
}

TEST_F(GoalSetFileTest, GeneratorMustFitTheGoalObject) {
  const GoalSet set = ParseGoalSet(Write("generator: rotation\nmax_angle_deg: 30\n"));
  const auto model = model::Model::Load(Task(set));
  EXPECT_THROW(GoalOverrides(set, *model, 0, 0), io::InputError);
}

}  // namespace
}  // namespace contactplan::plan
