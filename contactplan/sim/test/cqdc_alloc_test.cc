// A CQDC step allocates nothing on the heap after warm-up with the same contact count: the smoothed
// step with A, B and ∂λ/∂u on the Allegro scene and the planar hand
// (contactplan/testing/counting_allocator.h).
#include <gtest/gtest.h>

#include <string>

#include "contactplan/sim/cqdc.h"
#include "contactplan/testing/counting_allocator.h"

namespace contactplan::sim {
namespace {

class CqdcAllocation : public ::testing::TestWithParam<std::string> {};

TEST_P(CqdcAllocation, WarmSmoothedStepWithDerivativesDoesNotAllocate) {
  const std::string path =
      std::string(std::getenv("CONTACTPLAN_SOURCE_DIR")) + "/tasks/" + GetParam() + ".yaml";
  const auto model = model::Model::Load(model::ParseTaskFile(path, {"sim.mode=smoothed"}));
  CqdcSimulator simulator(model, CqdcOptions::FromTask(model->task()));
  const Eigen::VectorXd q = model->q_start();
  Eigen::VectorXd u = model->u_start();
  for (int i = 0; i < u.size(); ++i) u[i] += 0.02 * ((i % 2 == 0) ? 1.0 : -1.0);
  model->ClampCommand(u);
  ASSERT_EQ(simulator.Step(q, u, true).status, StepStatus::kSolved);
  StepStatus status = StepStatus::kNumericalFailure;
  bool has_derivatives = false;
  const long allocations = contactplan::testing::CountAllocations([&] {
    const StepResult& step = simulator.Step(q, u, true);
    status = step.status;
    has_derivatives = step.has_derivatives;
  });
  EXPECT_EQ(status, StepStatus::kSolved);
  EXPECT_TRUE(has_derivatives);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(contactplan::testing::CountAllocations([&] { simulator.Step(q, u, false); }), 0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, CqdcAllocation,
                         ::testing::Values("allegro_hand_ball", "planar_hand_ball"));

}  // namespace
}  // namespace contactplan::sim
