// Trust-region trajectory optimization: every accepted iteration decreases the true cost (checked
// against an independent rollout), the reported cost is that of the returned inputs, and the caps
// end every run with a status.
#include "contactplan/plan/local/trajopt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "contactplan/plan/local/test/plan_test_util.h"
#include "contactplan/sim/rollout.h"

namespace contactplan::plan {
namespace {

// Short horizons and a fixed iteration count: no tolerance stops the run early.
TrajoptOptions FixedIterations(int iterations) {
  TrajoptOptions options;
  options.horizon = 4;
  options.max_iterations = iterations;
  options.cost_tolerance = 0;
  options.relative_decrease_tolerance = 0;
  return options;
}

class TrajoptModels : public ::testing::TestWithParam<LocalModelKind> {};

TEST_P(TrajoptModels, AcceptedIterationsDecreaseTheTrueCost) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0]"});
  TrajoptOptions options;
  options.horizon = 8;
  options.max_iterations = 10;
  options.model = GetParam();
  options.randomized.samples = 20;
  options.randomized.threads = 1;
  TrajectoryOptimizer optimizer(model, options);
  const Eigen::VectorXd u_prev = model->u_start();
  // Guess: press 1 cm into the box, so that even the exact model sees the contact.
  Eigen::VectorXd u_press = u_prev;
  u_press[0] += 0.01;
  const TrajoptResult result = optimizer.Solve(model->q_start(), u_prev, {u_press});
  ASSERT_NE(result.status, TrajoptStatus::kRolloutFailed);
  ASSERT_FALSE(result.iterations.empty());
  double cost = result.initial_cost;
  int accepted = 0;
  for (size_t i = 0; i < result.iterations.size(); ++i) {
    const TrajoptIteration& it = result.iterations[i];
    EXPECT_DOUBLE_EQ(it.cost, cost) << "iteration " << i;
    if (it.accepted) {
      EXPECT_LT(it.candidate_cost, cost) << "iteration " << i;
      cost = it.candidate_cost;
      ++accepted;
    }
  }
  EXPECT_GT(accepted, 0) << result.summary();
  EXPECT_LT(result.cost, 0.5 * result.initial_cost) << result.summary();
  EXPECT_DOUBLE_EQ(result.cost, cost);

  // The reported cost is the true cost of the returned inputs, from a fresh simulator.
  sim::CqdcSimulator simulator(model, sim::CqdcOptions::FromTask(model->task()));
  const sim::RolloutResult rollout = sim::Rollout(&simulator, model->q_start(), result.u);
  ASSERT_EQ(rollout.status, sim::StepStatus::kSolved);
  const double independent = optimizer.Cost(rollout.q, rollout.u, u_prev);
  EXPECT_NEAR(independent, result.cost, 1e-9 * std::max(1.0, result.cost));
  EXPECT_LT((rollout.q.back() - result.q.back()).norm(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Kinds, TrajoptModels,
                         ::testing::Values(LocalModelKind::kMotionSet,
                                           LocalModelKind::kSmoothedTaylor,
                                           LocalModelKind::kExactTaylor,
                                           LocalModelKind::kRandomized),
                         [](const auto& info) { return std::string(ToString(info.param)); });

// Warm-started subproblem solves (TrajoptOptions::warm_start) reach the same iterates as cold ones,
// to the solver's tolerance, in fewer interior-point iterations. Smoothed Taylor models carry no
// contact cones, so that on the task's push along +x the subproblems keep their structure and
// every iteration after the first is warm started.
TEST(Trajopt, WarmStartedSubproblemsMatchColdOnesInFewerIterations) {
  const auto model = LoadTask("planar_pusher_box");
  TrajoptOptions options;
  options.horizon = 8;
  options.max_iterations = 10;
  options.model = LocalModelKind::kSmoothedTaylor;
  TrajoptResult results[2];
  for (bool warm : {false, true}) {
    options.warm_start = warm;
    TrajectoryOptimizer optimizer(model, options);
    results[warm ? 1 : 0] = optimizer.Solve(model->q_start(), model->u_start(), {});
  }
  const TrajoptResult& cold = results[0];
  const TrajoptResult& warm = results[1];
  ASSERT_EQ(cold.iterations.size(), warm.iterations.size()) << cold.summary() << "\n"
                                                            << warm.summary();
  ASSERT_GE(cold.iterations.size(), 3u) << cold.summary();
  int cold_ipm = 0, warm_ipm = 0;
  for (size_t i = 0; i < cold.iterations.size(); ++i) {
    const TrajoptIteration& c = cold.iterations[i];
    const TrajoptIteration& w = warm.iterations[i];
    EXPECT_EQ(c.solver_status, "solved") << "iteration " << i;
    EXPECT_EQ(w.solver_status, "solved") << "iteration " << i;
    EXPECT_EQ(c.accepted, w.accepted) << "iteration " << i;
    EXPECT_NEAR(c.predicted_cost, w.predicted_cost, 1e-6 * std::max(1.0, std::abs(c.cost)))
        << "iteration " << i;
    cold_ipm += c.solver_iterations;
    warm_ipm += w.solver_iterations;
  }
  EXPECT_LT(warm_ipm, cold_ipm);
  ASSERT_EQ(cold.u.size(), warm.u.size());
  for (size_t t = 0; t < cold.u.size(); ++t) EXPECT_LT((cold.u[t] - warm.u[t]).norm(), 1e-5);
}

TEST(Trajopt, KappaAnnealingFollowsTheGeometricSchedule) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0]"});
  TrajoptOptions options = FixedIterations(5);
  options.kappa_start = 100;
  options.kappa_end = 1600;
  TrajectoryOptimizer optimizer(model, options);
  const TrajoptResult result = optimizer.Solve(model->q_start(), model->u_start(), {});
  ASSERT_GE(result.iterations.size(), 2u) << result.summary();
  for (size_t i = 0; i < result.iterations.size(); ++i) {
    EXPECT_NEAR(result.iterations[i].kappa, 100.0 * std::pow(2.0, static_cast<double>(i)), 1e-9);
  }
}

// max_accepted_iterations = 1 (MPC's accepted_per_step) ends the run at the first accepted step:
// the same iterations as an unlimited run up to that step, and its candidate's cost. κ anneals
// downward here (1600 → 100), so the first rejected steps are retried on smoother models.
TEST(Trajopt, AcceptedStepLimitEndsAtTheFirstAcceptedStep) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0.02]"});
  TrajoptOptions options = FixedIterations(6);
  options.trust_radius = 0.3;  // Large enough that the first steps are rejected.
  options.kappa_start = 1600;
  options.kappa_end = 100;
  const TrajoptResult unlimited =
      TrajectoryOptimizer(model, options).Solve(model->q_start(), model->u_start(), {});
  size_t first = 0;
  while (first < unlimited.iterations.size() && !unlimited.iterations[first].accepted) ++first;
  ASSERT_LT(first + 1, unlimited.iterations.size()) << "no accepted step before the last iteration";
  ASSERT_GT(first, 0u) << "the first step was accepted: no retry to compare";

  options.max_accepted_iterations = 1;
  const TrajoptResult limited =
      TrajectoryOptimizer(model, options).Solve(model->q_start(), model->u_start(), {});
  ASSERT_EQ(limited.iterations.size(), first + 1) << limited.summary();
  for (size_t i = 0; i <= first; ++i) {
    EXPECT_EQ(limited.iterations[i].kappa, unlimited.iterations[i].kappa) << "iteration " << i;
    EXPECT_EQ(limited.iterations[i].accepted, unlimited.iterations[i].accepted)
        << "iteration " << i;
    EXPECT_EQ(limited.iterations[i].candidate_cost, unlimited.iterations[i].candidate_cost)
        << "iteration " << i;
  }
  EXPECT_EQ(limited.status, TrajoptStatus::kMaxIterations);
  EXPECT_EQ(limited.cost, unlimited.iterations[first].candidate_cost);
  EXPECT_LT(limited.cost, limited.initial_cost);
  // The reported cost is that of the returned inputs.
  TrajectoryOptimizer check(model, options);
  const sim::RolloutResult rollout = check.Rollout(model->q_start(), limited.u);
  EXPECT_NEAR(check.Cost(rollout.q, rollout.u, model->u_start()), limited.cost, 1e-12);
}

// The rollouts (the true cost) follow the task's step: in exact mode, the exact SOCP step, while
// the motion-set models are smoothed.
TEST(Trajopt, RolloutsFollowTheTasksExactStep) {
  const auto model = LoadTask("planar_pusher_box", {"sim.mode=exact", "sim.kappa=100"});
  TrajoptOptions options;
  options.horizon = 3;
  TrajectoryOptimizer optimizer(model, options);
  EXPECT_EQ(optimizer.simulator()->options().mode, model::StepMode::kExact);
  sim::CqdcSimulator exact(model, sim::CqdcOptions::FromTask(model->task()));
  Eigen::VectorXd u = model->u_start();
  u.array() += 0.02;
  model->ClampCommand(u);
  const sim::RolloutResult rollout = optimizer.Rollout(model->q_start(), {u});
  ASSERT_EQ(rollout.status, sim::StepStatus::kSolved);
  const Eigen::VectorXd expected = exact.Step(model->q_start(), rollout.u[0]).q_next;
  EXPECT_LT((rollout.q[1] - expected).norm(), 1e-9);
  // The box moved: the command pushes it, so the comparison is not between two resting states.
  EXPECT_GT((rollout.q[1] - model->q_start()).head(3).norm(), 1e-3);
}

TEST(Trajopt, IterationAndTimeCapsEndWithAStatus) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0.3]"});
  TrajoptOptions options = FixedIterations(3);
  TrajectoryOptimizer optimizer(model, options);
  TrajoptResult result = optimizer.Solve(model->q_start(), model->u_start(), {});
  EXPECT_LE(result.iterations.size(), 3u);
  EXPECT_NE(result.status, TrajoptStatus::kConverged) << result.summary();

  // A limit shorter than the first rollout: no iteration starts.
  options.max_iterations = 1000;
  options.time_limit_s = 1e-7;
  TrajectoryOptimizer timed(model, options);
  result = timed.Solve(model->q_start(), model->u_start(), {});
  EXPECT_EQ(result.status, TrajoptStatus::kTimeLimit) << result.summary();
  EXPECT_TRUE(result.iterations.empty());
  EXPECT_EQ(result.u.size(), 4u);
}

// The tolerance test also covers the cost that the last iteration's accepted step reached.
TEST(Trajopt, ReachingTheCostToleranceOnTheLastIterationIsConvergence) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0]"});
  TrajoptOptions options = FixedIterations(2);
  const TrajoptResult free_run =
      TrajectoryOptimizer(model, options).Solve(model->q_start(), model->u_start(), {});
  ASSERT_EQ(free_run.iterations.size(), 2u) << free_run.summary();
  ASSERT_TRUE(free_run.iterations.back().accepted) << free_run.summary();
  ASSERT_LT(free_run.cost, free_run.iterations.back().cost);

  options.cost_tolerance = free_run.cost;
  const TrajoptResult result =
      TrajectoryOptimizer(model, options).Solve(model->q_start(), model->u_start(), {});
  EXPECT_EQ(result.iterations.size(), 2u);
  EXPECT_EQ(result.cost, free_run.cost);
  EXPECT_EQ(result.status, TrajoptStatus::kConverged) << result.summary();
}

// An iteration whose subproblem did not solve has no prediction: its predicted cost and ratio are
// NaN (written as null), not 0.
TEST(Trajopt, AnUnsolvedSubproblemHasNoPredictionOrRatio) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0]"});
  TrajoptOptions options;
  options.horizon = 4;
  options.max_iterations = 2;
  options.solver.max_iterations = 1;
  const TrajoptResult result =
      TrajectoryOptimizer(model, options).Solve(model->q_start(), model->u_start(), {});
  ASSERT_FALSE(result.iterations.empty());
  for (const TrajoptIteration& it : result.iterations) {
    EXPECT_NE(it.solver_status, "solved");
    EXPECT_TRUE(std::isnan(it.predicted_cost)) << it.predicted_cost;
    EXPECT_TRUE(std::isnan(it.ratio)) << it.ratio;
    EXPECT_TRUE(std::isnan(it.candidate_cost)) << it.candidate_cost;
    EXPECT_FALSE(it.accepted);
  }
}

}  // namespace
}  // namespace contactplan::plan
