// MPC on the CQDC plant reaches an easy goal on every scene (the Allegro hand with the task's
// planner options); an unreachable goal ends with a status and the achieved error, within the step
// cap.
#include "contactplan/plan/local/mpc.h"

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "contactplan/plan/local/planner_options.h"
#include "contactplan/plan/local/test/plan_test_util.h"

namespace contactplan::plan {
namespace {

struct EasyGoal {
  std::string task;
  std::vector<std::string> overrides;
  int horizon;
  int steps;
  bool task_options = false;  // The task's planner section instead of the defaults below.
};

void PrintTo(const EasyGoal& goal, std::ostream* out) { *out << goal.task; }

class MpcOnCqdc : public ::testing::TestWithParam<EasyGoal> {};

TEST_P(MpcOnCqdc, ReachesAnEasyGoal) {
  const EasyGoal& param = GetParam();
  const auto model = LoadTask(param.task, param.overrides);
  MpcOptions options;
  if (param.task_options) {
    options = ParsePlannerOptions(model->task()).mpc;
  } else {
    options.trajopt.max_iterations = 3;
  }
  options.plant = PlantKind::kCqdc;
  options.max_steps = param.steps;
  options.trajopt.horizon = param.horizon;
  MpcController controller(model, options);
  const ObjectGoal& goal = controller.goal();
  const PoseError start = goal.Error(model->q_start());
  const MpcResult result = controller.Run(model->q_start());
  EXPECT_EQ(result.status, MpcStatus::kGoalReached)
      << result.summary() << " (start error " << start.position_m << " m, " << start.orientation_deg
      << " deg)";
  EXPECT_LE(result.final_error.position_m, goal.position_tolerance_m());
  EXPECT_LE(result.final_error.orientation_deg, goal.orientation_tolerance_deg());
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, MpcOnCqdc,
    ::testing::Values(EasyGoal{"planar_pusher_box", {"goal.position=[0.05, 0]"}, 6, 20},
                      EasyGoal{"planar_hand_ball", {"goal.yaw=0.2"}, 6, 20},
                      // 10 degrees about world z (the task's goal is 30).
                      EasyGoal{"allegro_hand_ball",
                               {"goal.quaternion=[0.9961946980917455, 0, 0, 0.08715574274765817]"},
                               10,
                               20,
                               true},
                      // A 2 cm push of the box along x with the iiwa's tool.
                      EasyGoal{"iiwa_box", {"goal.position=[0.62, 0, 0.05]"}, 6, 20},
                      // The cylinder turned by 0.1 rad between the two arms.
                      EasyGoal{"iiwa_bimanual_planar", {"goal.yaw=0.1"}, 6, 20},
                      // The GCS scenes, with the pusher started at the slider's −x face.
                      EasyGoal{"planar_pusher_sugar_box",
                               {"start.objects.sugar_box=[0, 0, 0]", "start.q_r=[-0.073, 0]",
                                "goal.position=[0.05, 0]", "goal.yaw=0"},
                               6,
                               20},
                      EasyGoal{"planar_pusher_tee",
                               {"start.objects.tee=[0, 0, 0]", "start.q_r=[-0.045, 0]",
                                "goal.position=[0.03, 0]", "goal.yaw=0"},
                               6,
                               20}),
    [](const auto& info) { return info.param.task; });

TEST(Mpc, StopsOnlyOnceHeldWithinTheScaledTolerances) {
  // A 5 cm push (tolerances 1 cm, 5 degrees), stopping at the first observation within them: at
  // scale 1 that comes at a few millimetres, at scale 0.25 only within 2.5 mm and 1.25 degrees.
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0]"});
  MpcOptions options = ParsePlannerOptions(model->task()).mpc;
  options.plant = PlantKind::kCqdc;
  options.max_steps = 30;
  options.goal_hold_steps = 1;
  MpcController loose(model, options);
  const MpcResult at_tolerance = loose.Run(model->q_start());
  options.stop_tolerance_scale = 0.25;
  MpcController tight(model, options);
  const MpcResult scaled = tight.Run(model->q_start());
  const ObjectGoal& goal = tight.goal();
  const double position_m = 0.25 * goal.position_tolerance_m();
  const double orientation_deg = 0.25 * goal.orientation_tolerance_deg();
  ASSERT_EQ(at_tolerance.status, MpcStatus::kGoalReached) << at_tolerance.summary();
  EXPECT_LE(at_tolerance.final_error.position_m, goal.position_tolerance_m());
  // The unscaled run stops outside the scaled tolerances, so the scaled test is not met for free.
  ASSERT_TRUE(at_tolerance.final_error.position_m > position_m ||
              at_tolerance.final_error.orientation_deg > orientation_deg)
      << at_tolerance.summary();
  ASSERT_EQ(scaled.status, MpcStatus::kGoalReached) << scaled.summary();
  EXPECT_GT(scaled.u.size(), at_tolerance.u.size());
  EXPECT_LE(scaled.final_error.position_m, position_m) << scaled.summary();
  EXPECT_LE(scaled.final_error.orientation_deg, orientation_deg) << scaled.summary();
  // Every earlier observation was outside the scaled tolerances (else MPC would have stopped).
  for (size_t k = 0; k + 1 < scaled.q.size(); ++k) {
    EXPECT_FALSE(goal.Reached(scaled.q[k], 0.25)) << "observation " << k;
  }
}

TEST(Mpc, UnreachableGoalEndsWithStatusAndError) {
  // The pusher's joints end at x = 0.6 and the box's −x face is 0.065 m from its centre (pusher
  // radius included): the box centre can never pass x ≈ 0.665, 0.335 m short of the goal.
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[1.0, 0]"});
  MpcOptions options;
  options.plant = PlantKind::kCqdc;
  options.max_steps = 8;
  options.trajopt.horizon = 4;
  options.trajopt.max_iterations = 2;
  MpcController controller(model, options);
  const MpcResult result = controller.Run(model->q_start());
  EXPECT_EQ(result.status, MpcStatus::kMaxSteps) << result.summary();
  EXPECT_EQ(result.u.size(), 8u);
  EXPECT_GT(result.final_error.position_m, 0.3);
  EXPECT_LT(result.time_s, 30.0);
}

}  // namespace
}  // namespace contactplan::plan
