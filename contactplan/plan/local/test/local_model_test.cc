// Local models and the trajopt subproblem against independent references: the motion set keeps the
// predicted impulses inside the friction cones where the Taylor model does not, and on a
// fixed-contact case (no active inequality) the conic subproblem's solution equals the minimizer of
// the condensed quadratic built here from the same A_t, B_t.
#include "contactplan/plan/local/local_model.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <limits>
#include <random>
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

// The cones the subproblem leaves out (LocalModel::ConeImpliedByTrustRegion) hold for every δu in
// the trust region: checked along the directions that shrink λ_0 and grow λ_t fastest and on 2000
// random δu on and inside the sphere ‖δu‖ = ε, on the Allegro start, where some contacts press
// and the links farther away do not.
TEST(MotionSet, ConesLeftOutAreImpliedByTheTrustRegion) {
  const auto model = LoadTask("allegro_hand_ball");
  Eigen::VectorXd u = model->u_start();
  u.array() += 0.02;
  LocalModelBuilder builder(model, LocalModelOptions{LocalModelKind::kMotionSet, {}});
  const LocalModel local = builder.Build(model->q_start(), u, 1000.0);
  ASSERT_TRUE(local.valid) << local.status;
  const int rows = 1 + local.tangent_dim;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // Several ε, so that contacts near the criterion's boundary are left out at some of them.
  for (double epsilon : {0.05, 0.02, 0.01, 0.005}) {
    int implied = 0, kept = 0;
    for (int i = 0; i < local.num_contacts(); ++i) {
      if (!local.ConeImpliedByTrustRegion(i, epsilon)) {
        ++kept;
        continue;
      }
      ++implied;
      // The directions that shrink λ_0 and grow λ_t fastest (and their sums), then random ones.
      const Eigen::MatrixXd B = local.B_lambda.middleRows(rows * i, rows);
      const Eigen::VectorXd b_0 = -B.row(0).transpose().normalized();
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B.bottomRows(rows - 1), Eigen::ComputeThinV);
      const Eigen::VectorXd v_1 = svd.matrixV().col(0);
      std::vector<Eigen::VectorXd> directions = {b_0, v_1, -v_1, b_0 + v_1, b_0 - v_1};
      for (int k = 0; k < 2000; ++k) {
        Eigen::VectorXd d(model->nq_r());
        for (int j = 0; j < d.size(); ++j) d[j] = normal(rng);
        directions.push_back(d.normalized() * (k % 2 == 0 ? 1.0 : uniform(rng)));
      }
      double min_margin = std::numeric_limits<double>::infinity();
      for (const Eigen::VectorXd& d : directions) {
        const Eigen::VectorXd du = epsilon * d / std::max(1.0, d.norm());
        const Eigen::VectorXd lambda = local.PredictLambda(du).segment(rows * i, rows);
        min_margin = std::min(min_margin, lambda(0) - lambda.tail(rows - 1).norm());
      }
      EXPECT_GE(min_margin, 0.0) << "contact " << i << " left out at epsilon " << epsilon
                                 << " but its cone can be left";
    }
    EXPECT_GT(implied, 0) << "no cone left out at epsilon " << epsilon
                          << ": the test shows nothing";
    EXPECT_GT(kept, 0) << "every cone left out at epsilon " << epsilon;

    // The subproblem carries exactly the kept cones next to the trust-region cone.
    TrajoptOptions options;
    options.horizon = 1;
    const ObjectGoal goal(*model);
    Eigen::SparseMatrix<double> P_cost;
    Eigen::VectorXd c_cost;
    const opt::ConicProblem problem =
        BuildTrajoptSubproblem(*model, goal, options, {local}, {model->q_start(), local.f_bar}, {u},
                               model->u_start(), epsilon, &P_cost, &c_cost);
    EXPECT_EQ(static_cast<int>(problem.cones.second_order.size()), 1 + kept);
  }
}

// Rounding residue in the local models (here 1e-16 of a block's largest entry where the model has
// an exact zero) leaves the subproblem's sparsity pattern, and so the conic solver's structure,
// as it was; an entry of 1e-9 of the largest is kept.
TEST(TrajoptSubproblem, RoundingResidueLeavesTheSparsityPatternAlone) {
  const auto model = LoadTask("planar_pusher_box", {"goal.position=[0.05, 0.01]"});
  const ObjectGoal goal(*model);
  Eigen::VectorXd u = model->u_start();
  u[0] += 0.01;
  const int T = 3;
  const Nominal nominal = BuildNominal(model, LocalModelKind::kMotionSet, u, T);
  TrajoptOptions options;
  options.horizon = T;
  const auto build = [&](const std::vector<LocalModel>& models) {
    Eigen::SparseMatrix<double> P_cost;
    Eigen::VectorXd c_cost;
    return BuildTrajoptSubproblem(*model, goal, options, models, nominal.q, nominal.u,
                                  model->u_start(), 0.05, &P_cost, &c_cost);
  };
  const opt::ConicProblem reference = build(nominal.models);
  // Residue in the blocks the subproblem reads: A from knot 1 on, B, and each contact's rows of
  // B_λ (the cones the trust region implies are left out: their rows are not read).
  int zeros = 0;
  std::vector<LocalModel> residue = nominal.models, small = nominal.models;
  const auto add_residue = [&zeros](Eigen::Ref<Eigen::MatrixXd> block) {
    const double largest = block.cwiseAbs().maxCoeff();
    if (!(largest > 0.0)) return;
    for (Eigen::Index j = 0; j < block.cols(); ++j) {
      for (Eigen::Index i = 0; i < block.rows(); ++i) {
        if (block(i, j) == 0.0) {
          block(i, j) = 1e-16 * largest;
          ++zeros;
        }
      }
    }
  };
  for (size_t t = 0; t < residue.size(); ++t) {
    LocalModel& local = residue[t];
    if (t > 0) add_residue(local.A);
    add_residue(local.B);
    const int rows = 1 + local.tangent_dim;
    for (int i = 0; i < local.num_contacts(); ++i) {
      add_residue(local.B_lambda.middleRows(rows * i, rows));
    }
  }
  ASSERT_GT(zeros, 0) << "the local models have no exact zeros: the test shows nothing";
  const opt::ConicProblem with_residue = build(residue);
  opt::ConicSolver solver;
  solver.Setup(reference, opt::SolverOptions());
  EXPECT_TRUE(solver.HasStructure(with_residue));
  EXPECT_EQ(with_residue.A.nonZeros(), reference.A.nonZeros());

  Eigen::MatrixXd& B = small[0].B;
  Eigen::Index k = 0;
  while (k < B.size() && B.data()[k] != 0.0) ++k;
  ASSERT_LT(k, B.size()) << "B_0 has no exact zero";
  B.data()[k] = 1e-9 * B.cwiseAbs().maxCoeff();
  const opt::ConicProblem with_small = build(small);
  EXPECT_EQ(with_small.A.nonZeros(), reference.A.nonZeros() + 1);
  EXPECT_FALSE(solver.HasStructure(with_small));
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
