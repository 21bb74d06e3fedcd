// Counts heap allocations during warm solves (contactplan/testing/counting_allocator.h).
#include <gtest/gtest.h>

#include "contactplan/sim/barrier_step.h"
#include "contactplan/sim/test/random_step_problem.h"
#include "contactplan/testing/counting_allocator.h"

namespace contactplan::sim {
namespace {

using contactplan::testing::CountAllocations;

// Solves + differentiates once (warm-up), then counts allocations of solving + differentiating
// `second` with the same sizes; `second_result` receives that solve's result when non-null.
long WarmAllocations(const StepProblem& first, const StepProblem& second,
                     const BarrierOptions& options, int num_parameters, bool with_dJc,
                     BarrierResult* second_result = nullptr) {
  StepProblemTangent tangent;
  tangent.dtau = Eigen::MatrixXd::Ones(first.num_velocities(), num_parameters);
  tangent.dphi = Eigen::MatrixXd::Ones(first.num_contacts(), num_parameters);
  if (with_dJc) tangent.dJc.assign(num_parameters, 0.1 * first.Jc);
  BarrierWorkspace workspace;
  BarrierResult result;
  StepDerivatives derivatives;
  SolveBarrierStep(first, options, &workspace, &result);
  EXPECT_EQ(result.status, BarrierStatus::kConverged) << result.Summary();
  EXPECT_TRUE(ComputeBarrierStepDerivatives(first, tangent, &workspace, &derivatives));
  bool derivatives_ok = false;
  const long count = CountAllocations([&] {
    SolveBarrierStep(second, options, &workspace, &result);
    derivatives_ok = ComputeBarrierStepDerivatives(second, tangent, &workspace, &derivatives);
  });
  EXPECT_EQ(result.status, BarrierStatus::kConverged) << result.Summary();
  EXPECT_TRUE(derivatives_ok);
  if (second_result != nullptr) *second_result = result;
  return count;
}

TEST(BarrierStepAllocations, WarmIcecreamSolveAndDerivativesDoNotAllocate) {
  const StepProblem first = RandomStepProblem(22, 16, 2, 1);
  StepProblem second = first;
  second.tau = RandomStepProblem(22, 16, 2, 2).tau;
  BarrierOptions options;
  EXPECT_EQ(WarmAllocations(first, second, options, 38, false), 0);
  EXPECT_EQ(WarmAllocations(first, second, options, 3, true), 0);
}

TEST(BarrierStepAllocations, WarmPlanarPyramidSolveAndDerivativesDoNotAllocate) {
  const StepProblem first = RandomStepProblem(7, 4, 1, 3);
  const StepProblem second = RandomStepProblem(7, 4, 1, 4);
  BarrierOptions options;
  options.cone = ConeModel::kPyramid;
  EXPECT_EQ(WarmAllocations(first, second, options, 4, false), 0);
}

TEST(BarrierStepAllocations, WarmPhase1AndContinuationDoNotAllocate) {
  StepProblem penetrating = RandomStepProblem(8, 2, 2, 5);
  penetrating.phi << -0.02, -0.01;
  BarrierOptions options;
  BarrierResult result;
  EXPECT_EQ(WarmAllocations(penetrating, penetrating, options, 4, false, &result), 0);
  EXPECT_GT(result.phase1_iterations, 0);

  const StepProblem stiff = RandomStepProblem(10, 12, 2, 41);
  options.kappa = 1e4;
  options.max_newton_iterations = 12;
  EXPECT_EQ(WarmAllocations(stiff, stiff, options, 4, false, &result), 0);
  EXPECT_GT(result.continuation_stages, 0);
}

}  // namespace
}  // namespace contactplan::sim
