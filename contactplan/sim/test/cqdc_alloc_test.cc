// A CQDC step allocates nothing on the heap after warm-up with the same contact count: the smoothed
// and the exact step with A, B and ∂λ/∂u on the Allegro scene and the planar hand, cold and
// warm-started, with moving and with frozen objects (mass_scale = 0)
// (contactplan/testing/counting_allocator.h).
#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <vector>

#include "contactplan/sim/cqdc.h"
#include "contactplan/testing/counting_allocator.h"
#include "contactplan/testing/source_dir.h"

namespace contactplan::sim {
namespace {

// Scene, and whether each step is warm-started from the previous one (CqdcOptions::warm_start).
class CqdcAllocation : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

// Steps once with derivatives (warm-up), then counts the allocations of a step with A, B and ∂λ/∂u
// and of one without, in sim mode `mode` (and with the task's mass_scale replaced by `mass_scale`
// when not empty).
void ExpectWarmStepsDoNotAllocate(const std::string& scene, bool warm_start,
                                  const std::string& mode, const std::string& mass_scale = "") {
  const std::string path = contactplan::testing::SourceDir() + "/tasks/" + scene + ".yaml";
  std::vector<std::string> overrides = {"sim.mode=" + mode};
  if (!mass_scale.empty()) overrides.push_back("sim.mass_scale=" + mass_scale);
  const auto model = model::Model::Load(model::ParseTaskFile(path, overrides));
  CqdcOptions options = CqdcOptions::FromTask(model->task());
  options.warm_start = warm_start;
  CqdcSimulator simulator(model, options);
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

TEST_P(CqdcAllocation, WarmSmoothedStepWithDerivativesDoesNotAllocate) {
  ExpectWarmStepsDoNotAllocate(std::get<0>(GetParam()), std::get<1>(GetParam()), "smoothed");
}

TEST_P(CqdcAllocation, WarmExactStepWithDerivativesDoesNotAllocate) {
  ExpectWarmStepsDoNotAllocate(std::get<0>(GetParam()), std::get<1>(GetParam()), "exact");
}

// Frozen objects: the decision variables are the robot's velocities only.
TEST_P(CqdcAllocation, FrozenObjectStepsDoNotAllocate) {
  ExpectWarmStepsDoNotAllocate(std::get<0>(GetParam()), std::get<1>(GetParam()), "smoothed", "0");
  ExpectWarmStepsDoNotAllocate(std::get<0>(GetParam()), std::get<1>(GetParam()), "exact", "0");
}

INSTANTIATE_TEST_SUITE_P(Scenes, CqdcAllocation,
                         ::testing::Combine(::testing::Values("allegro_hand_ball",
                                                              "planar_hand_ball"),
                                            ::testing::Bool()),
                         [](const ::testing::TestParamInfo<CqdcAllocation::ParamType>& info) {
                           return std::get<0>(info.param) +
                                  (std::get<1>(info.param) ? "_warm_start" : "_cold");
                         });

}  // namespace
}  // namespace contactplan::sim
