// Local models and the trajopt subproblem against independent references: the motion set keeps the
// predicted impulses inside the friction cones where the Taylor model does not, and on a
// fixed-contact case (no active inequality) the conic subproblem's solution equals the minimizer of
// the condensed quadratic built here from the same A_t, B_t.
#include "contactplan/plan/local/local_model.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <vector>

#include "contactplan/opt/conic_solver.h"
#include "contactplan/plan/local/goal.h"
#include "contactplan/plan/local/test/plan_test_util.h"
#include "contactplan/plan/local/trajopt.h"
#include "contactplan/sim/rollout.h"

namespace contactplan::plan {
namespace {

struct Nominal {
  std::vector<Eigen::VectorXd> q, u;
  std::vector<LocalModel> models;
};

// Rollout of a constant command from the start and the local models of `kind` along it.
Nominal BuildNominal(const std::shared_ptr<const model::Model>& model, LocalModelKind kind,
                     const Eigen::VectorXd& u, int T) {
  sim::CqdcSimulator simulator(model, sim::CqdcOptions::FromTask(model->task()));
  const sim::RolloutResult rollout =
      sim::Rollout(&simulator, model->q_start(), std::vector<Eigen::VectorXd>(T, u));
  EXPECT_EQ(rollout.status, sim::StepStatus::kSolved);
  LocalModelBuilder builder(model, LocalModelOptions{kind, {}});
  Nominal nominal{rollout.q, rollout.u, {}};
  for (int t = 0; t < T; ++t) {
    nominal.models.push_back(builder.Build(rollout.q[t], rollout.u[t], model->task().sim.kappa));
    EXPECT_TRUE(nominal.models.back().valid) << nominal.models.back().status;
  }
  return nominal;
}

// The box is to come back toward the pusher (−x): only pulling would do it in one move.
TEST(MotionSet, PredictedImpulsesStayInFrictionCones) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[-0.1, 0]"});
  const ObjectGoal goal(*model);
  Eigen::VectorXd u = model->u_start();
  u[0] += 0.02;  // Press into the box.
  const int T = 4;
  TrajoptOptions options;
  options.horizon = T;
  for (LocalModelKind kind : {LocalModelKind::kMotionSet, LocalModelKind::kSmoothedTaylor}) {
    const Nominal nominal = BuildNominal(model, kind, u, T);
    ASSERT_GT(nominal.models[1].num_contacts(), 0);
    Eigen::SparseMatrix<double> P_cost;
    Eigen::VectorXd c_cost;
    const opt::ConicProblem problem = BuildTrajoptSubproblem(
        *model, goal, options, nominal.models, nominal.q, nominal.u, u, 0.05, &P_cost, &c_cost);
    const opt::SolveResult solution = opt::Solve(problem);
    ASSERT_EQ(solution.status, opt::SolveStatus::kSolved) << solution.summary();
    double min_margin = 1e9;
    for (int t = 0; t < T; ++t) {
      const Eigen::VectorXd du = solution.x.segment(t * model->nq_r(), model->nq_r());
      min_margin = std::min(min_margin, nominal.models[t].ConeMargin(du));
      if (kind == LocalModelKind::kMotionSet) {
        EXPECT_TRUE(nominal.models[t].InMotionSet(du, 0.05, 1e-6)) << "knot " << t;
      }
    }
    if (kind == LocalModelKind::kMotionSet) {
      EXPECT_GE(min_margin, -1e-6) << "motion set: predicted lambda leaves the cone";
    } else {
      // The reference: without the cone constraints the model promises to pull.
      EXPECT_LT(min_margin, -1e-3) << "smoothed Taylor stayed in the cones: the test shows nothing";
    }
  }
}

TEST(MotionSet, SmoothedImpulsesAreStrictlyInsideTheCones) {
  const auto model = LoadTask("planar_hand_ball");
  Eigen::VectorXd u = model->u_start();
  u[0] += 0.05;
  u[2] -= 0.05;
  LocalModelBuilder builder(model, LocalModelOptions{LocalModelKind::kMotionSet, {}});
  const LocalModel local = builder.Build(model->q_start(), u, 100.0);
  ASSERT_TRUE(local.valid) << local.status;
  ASSERT_GT(local.num_contacts(), 0);
  EXPECT_GT(local.ConeMargin(Eigen::VectorXd::Zero(model->nq_r())), 0.0);
}

// Fixed contact (the pusher pressing the box, smoothed Taylor: no cone constraints) with a trust
// region too large to be active: the subproblem reduces to an unconstrained quadratic in δu.
TEST(TrajoptSubproblem, MatchesCondensedQuadraticOnFixedContact) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0.01]", "goal.yaw=0.05"});
  const ObjectGoal goal(*model);
  Eigen::VectorXd u = model->u_start();
  u[0] += 0.01;
  const int T = 5, nq = model->nq(), nr = model->nq_r();
  const Nominal nominal = BuildNominal(model, LocalModelKind::kSmoothedTaylor, u, T);
  TrajoptOptions options;
  options.horizon = T;
  options.running_weight = 0.3;
  options.input_weight = 2.0;
  options.max_command_offset = 0.0;
  const Eigen::VectorXd u_prev = model->u_start();
  Eigen::SparseMatrix<double> P_cost;
  Eigen::VectorXd c_cost;
  const opt::ConicProblem problem = BuildTrajoptSubproblem(
      *model, goal, options, nominal.models, nominal.q, nominal.u, u_prev, 1e3, &P_cost, &c_cost);
  opt::SolverOptions solver;
  solver.tol_gap_abs = solver.tol_gap_rel = solver.tol_feas = 1e-10;
  const opt::SolveResult solution = opt::Solve(problem, solver);
  ASSERT_EQ(solution.status, opt::SolveStatus::kSolved) << solution.summary();

  // δq_t = Σ_{s<t} G_{t,s} δu_s with G_{t,s} = A_{t−1} ⋯ A_{s+1} B_s.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(T * nq, T * nr);
  for (int t = 1; t <= T; ++t) {
    for (int s = 0; s < t; ++s) {
      Eigen::MatrixXd block = nominal.models[s].B;
      for (int k = s + 1; k < t; ++k) block = nominal.models[k].A * block;
      G.block((t - 1) * nq, s * nr, nq, nr) = block;
    }
  }
  // H δu = −g: goal terms Σ w_t ‖r̄_t + C_t δq_t‖²_W and input terms Σ w_u ‖Δū_t + (D δu)_t‖².
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(T * nr, T * nr);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(T * nr);
  for (int t = 1; t <= T; ++t) {
    const double w = t == T ? 1.0 : options.running_weight;
    Eigen::VectorXd r;
    Eigen::MatrixXd C;
    goal.Linearize(nominal.q[t], &r, &C);
    const Eigen::MatrixXd CG = C * G.middleRows((t - 1) * nq, nq);
    H += w * CG.transpose() * goal.weight().asDiagonal() * CG;
    g += w * CG.transpose() * goal.weight().cwiseProduct(r);
  }
  Eigen::MatrixXd D = Eigen::MatrixXd::Identity(T * nr, T * nr);
  Eigen::VectorXd delta(T * nr);
  for (int t = 0; t < T; ++t) {
    if (t > 0) D.block(t * nr, (t - 1) * nr, nr, nr) = -Eigen::MatrixXd::Identity(nr, nr);
    delta.segment(t * nr, nr) = nominal.u[t] - (t == 0 ? u_prev : nominal.u[t - 1]);
  }
  H += options.input_weight * D.transpose() * D;
  g += options.input_weight * D.transpose() * delta;
  const Eigen::VectorXd du_direct = H.ldlt().solve(-g);
  const Eigen::VectorXd du_conic = solution.x.head(T * nr);
  EXPECT_LT((du_conic - du_direct).norm(), 1e-6 * std::max(1.0, du_direct.norm()))
      << "conic\n"
      << du_conic.transpose() << "\ndirect\n"
      << du_direct.transpose();
  EXPECT_GT(du_direct.norm(), 1e-3) << "trivial case";
  EXPECT_LT(du_direct.norm(), 1e3);
  // δq of the conic solution follows the linear dynamics.
  const Eigen::VectorXd dq_conic = solution.x.tail(T * nq);
  EXPECT_LT((dq_conic - G * du_conic).norm(), 1e-6 * std::max(1.0, dq_conic.norm()));
}

}  // namespace
}  // namespace contactplan::plan
