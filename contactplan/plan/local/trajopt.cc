#include "contactplan/plan/local/trajopt.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"

namespace contactplan::plan {
namespace {

using io::Clock;
using io::SecondsSince;

// Entries at or below kBlockFloor times the block's largest magnitude are rounding residue (such
// as (1 + 3e-16) − 1 in a derivative): leaving them out keeps the subproblem's sparsity pattern,
// and with it the conic solver's symbolic analysis and warm start, from changing with rounding.
constexpr double kBlockFloor = 1e-12;

void AddBlock(std::vector<Eigen::Triplet<double>>* triplets, int row, int col,
              const Eigen::MatrixXd& block, double scale) {
  if (block.size() == 0) return;
  const double threshold = kBlockFloor * block.cwiseAbs().maxCoeff();
  for (int j = 0; j < block.cols(); ++j) {
    for (int i = 0; i < block.rows(); ++i) {
      if (std::abs(block(i, j)) > threshold) {
        triplets->emplace_back(row + i, col + j, scale * block(i, j));
      }
    }
  }
}

}  // namespace

void CheckTrajoptOptions(const TrajoptOptions& o) {
  const auto require = [](bool ok, const char* key, const char* expected) {
    if (!ok) throw io::InputError("", std::string("planner.") + key, expected);
  };
  const auto finite = [](double x) { return std::isfinite(x); };
  require(o.horizon >= 1, "horizon", "an integer >= 1");
  require(o.max_iterations >= 1, "iterations", "an integer >= 1");
  require(o.max_accepted_iterations >= 0, "accepted_per_step", "an integer >= 0 (0: no limit)");
  require(finite(o.time_limit_s) && o.time_limit_s > 0, "time_limit_s", "a finite time > 0");
  require(finite(o.min_trust_radius) && o.min_trust_radius > 0, "min_trust_radius",
          "a finite radius > 0");
  require(finite(o.max_trust_radius) && o.max_trust_radius >= o.min_trust_radius,
          "max_trust_radius", "a finite radius >= min_trust_radius");
  require(o.trust_radius >= o.min_trust_radius && o.trust_radius <= o.max_trust_radius,
          "trust_radius", "a radius in [min_trust_radius, max_trust_radius]");
  require(finite(o.shrink_ratio) && finite(o.grow_ratio) && o.shrink_ratio < o.grow_ratio,
          "shrink_ratio", "shrink_ratio < grow_ratio, both finite");
  require(o.accept_ratio > 0 && o.accept_ratio <= o.shrink_ratio, "accept_ratio",
          "a ratio in (0, shrink_ratio]");
  require(o.shrink_factor > 0 && o.shrink_factor < 1, "shrink_factor", "a factor in (0, 1)");
  require(finite(o.grow_factor) && o.grow_factor > 1, "grow_factor", "a finite factor > 1");
  require(finite(o.cost_tolerance) && o.cost_tolerance >= 0, "cost_tolerance",
          "a finite tolerance >= 0");
  require(finite(o.relative_decrease_tolerance) && o.relative_decrease_tolerance >= 0,
          "relative_decrease_tolerance", "a finite tolerance >= 0");
  require(finite(o.running_weight) && o.running_weight >= 0, "running_weight",
          "a finite weight >= 0");
  require(finite(o.input_weight) && o.input_weight > 0, "input_weight", "a finite weight > 0");
  require(finite(o.proximal_weight) && o.proximal_weight >= 0, "proximal_weight",
          "a finite weight >= 0");
  require(finite(o.max_command_offset) && o.max_command_offset >= 0, "max_command_offset",
          "a finite offset >= 0 (0: no limit)");
  require(finite(o.kappa_start) && o.kappa_start >= 0, "kappa_start",
          "a finite barrier weight >= 0 (0: the task's kappa)");
  require(finite(o.kappa_end) && o.kappa_end >= 0, "kappa_end",
          "a finite barrier weight >= 0 (0: kappa_start)");
  require(o.kappa_iterations >= 0, "kappa_iterations", "an integer >= 0 (0: iterations)");
}

const char* ToString(TrajoptStatus status) {
  switch (status) {
    case TrajoptStatus::kConverged:
      return "converged";
    case TrajoptStatus::kMaxIterations:
      return "max_iterations";
    case TrajoptStatus::kTimeLimit:
      return "time_limit";
    case TrajoptStatus::kTrustRegionCollapsed:
      return "trust_region_collapsed";
    case TrajoptStatus::kRolloutFailed:
      return "rollout_failed";
    case TrajoptStatus::kSubproblemFailed:
      return "subproblem_failed";
  }
  return "unknown";
}

std::string TrajoptResult::summary() const {
  std::ostringstream out;
  int accepted = 0;
  for (const TrajoptIteration& it : iterations) accepted += it.accepted ? 1 : 0;
  out << "trajopt " << ToString(status) << ": cost " << initial_cost << " -> " << cost << " in "
      << iterations.size() << " iterations (" << accepted << " accepted), " << time_s << " s";
  return out.str();
}

opt::ConicProblem BuildTrajoptSubproblem(
    const model::Model& model, const ObjectGoal& goal, const TrajoptOptions& options,
    const std::vector<LocalModel>& models, const std::vector<Eigen::VectorXd>& q_bar,
    const std::vector<Eigen::VectorXd>& u_bar, const Eigen::VectorXd& u_prev, double trust_radius,
    Eigen::SparseMatrix<double>* P_cost, Eigen::VectorXd* c_cost) {
  const int T = static_cast<int>(u_bar.size());
  const int nq = model.nq(), nr = model.nq_r();
  const int n = T * (nr + nq);
  auto du = [&](int t) { return t * nr; };
  auto dq = [&](int t) { return T * nr + (t - 1) * nq; };  // t = 1 … T.

  // Cost: goal residuals on δq_t, input differences and the proximal term on δu_t; P as the
  // triplets of its upper triangle (duplicates are summed).
  std::vector<Eigen::Triplet<double>> P_upper;
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd& W = goal.weight();
  Eigen::VectorXd r;
  Eigen::MatrixXd C;
  for (int t = 1; t <= T; ++t) {
    const double w = t == T ? 1.0 : options.running_weight;
    if (w == 0.0) continue;
    goal.Linearize(q_bar[static_cast<size_t>(t)], &r, &C);
    const Eigen::MatrixXd block = 2.0 * w * C.transpose() * W.asDiagonal() * C;
    for (int j = 0; j < nq; ++j) {
      for (int i = 0; i <= j; ++i) {
        if (block(i, j) != 0.0) P_upper.emplace_back(dq(t) + i, dq(t) + j, block(i, j));
      }
    }
    c.segment(dq(t), nq) += 2.0 * w * C.transpose() * W.cwiseProduct(r);
  }
  const double wu = options.input_weight;
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd previous = t == 0 ? u_prev : u_bar[static_cast<size_t>(t - 1)];
    const Eigen::VectorXd delta = u_bar[static_cast<size_t>(t)] - previous;
    for (int j = 0; j < nr; ++j) {
      P_upper.emplace_back(du(t) + j, du(t) + j, 2.0 * wu);
      if (t > 0) {
        P_upper.emplace_back(du(t - 1) + j, du(t - 1) + j, 2.0 * wu);
        P_upper.emplace_back(du(t - 1) + j, du(t) + j, -2.0 * wu);
      }
    }
    c.segment(du(t), nr) += 2.0 * wu * delta;
    if (t > 0) c.segment(du(t - 1), nr) -= 2.0 * wu * delta;
  }
  P_cost->resize(n, n);
  P_cost->setFromTriplets(P_upper.begin(), P_upper.end());
  *c_cost = c;
  if (options.proximal_weight > 0) {
    for (int k = 0; k < T * nr; ++k) P_upper.emplace_back(k, k, 2.0 * options.proximal_weight);
  }

  // Constraints, cone by cone: dynamics (zero), joint limits (nonnegative), trust region and
  // motion-set cones (second order).
  std::vector<Eigen::Triplet<double>> A;
  std::vector<double> b;
  opt::ConicProblem problem;
  int row = 0;
  for (int t = 0; t < T; ++t) {
    const LocalModel& local = models[static_cast<size_t>(t)];
    for (int i = 0; i < nq; ++i) A.emplace_back(row + i, dq(t + 1) + i, 1.0);
    if (local.valid) {
      AddBlock(&A, row, du(t), local.B, -1.0);
      if (t > 0) AddBlock(&A, row, dq(t), local.A, -1.0);
    } else if (t > 0) {
      AddBlock(&A, row, dq(t), Eigen::MatrixXd::Identity(nq, nq), -1.0);
    }
    b.insert(b.end(), static_cast<size_t>(nq), 0.0);
    row += nq;
  }
  problem.cones.zero = row;
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd& u = u_bar[static_cast<size_t>(t)];
    for (int j = 0; j < nr; ++j) {
      const model::RobotJointInfo& joint = model.robot_joints()[static_cast<size_t>(j)];
      if (!joint.limited) continue;
      A.emplace_back(row, du(t) + j, 1.0);
      b.push_back(std::max(0.0, joint.upper - u[j]));
      A.emplace_back(row + 1, du(t) + j, -1.0);
      b.push_back(std::max(0.0, u[j] - joint.lower));
      row += 2;
    }
  }
  if (options.max_command_offset > 0) {
    const double bound = options.max_command_offset;
    for (int t = 0; t < T; ++t) {
      const Eigen::VectorXd& u = u_bar[static_cast<size_t>(t)];
      const Eigen::VectorXd& q = q_bar[static_cast<size_t>(t)];
      for (int j = 0; j < nr; ++j) {
        const int qj = model.robot_joints()[static_cast<size_t>(j)].q_index;
        const double offset = u[j] - q[qj];
        for (double sign : {1.0, -1.0}) {  // sign (u + δu − q_r − δq_r) ≤ b.
          A.emplace_back(row, du(t) + j, sign);
          if (t > 0) A.emplace_back(row, dq(t) + qj, -sign);
          b.push_back(std::max(0.0, bound - sign * offset));
          ++row;
        }
      }
    }
  }
  problem.cones.nonnegative = row - problem.cones.zero;
  for (int t = 0; t < T; ++t) {
    b.push_back(trust_radius);
    for (int j = 0; j < nr; ++j) {
      A.emplace_back(row + 1 + j, du(t) + j, -1.0);
      b.push_back(0.0);
    }
    problem.cones.second_order.push_back(1 + nr);
    row += 1 + nr;
  }
  for (int t = 0; t < T; ++t) {
    const LocalModel& local = models[static_cast<size_t>(t)];
    if (!local.valid || !local.cone_constraints) continue;
    const int rows = 1 + local.tangent_dim;
    for (int i = 0; i < local.num_contacts(); ++i) {
      if (local.ConeImpliedByTrustRegion(i, trust_radius)) continue;
      AddBlock(&A, row, du(t), local.B_lambda.middleRows(rows * i, rows), -1.0);
      for (int k = 0; k < rows; ++k) b.push_back(local.lambda_bar[rows * i + k]);
      problem.cones.second_order.push_back(rows);
      row += rows;
    }
  }
  problem.A.resize(row, n);
  problem.A.setFromTriplets(A.begin(), A.end());
  problem.b = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  problem.P.resize(n, n);
  problem.P.setFromTriplets(P_upper.begin(), P_upper.end());
  problem.c = c;
  return problem;
}

TrajectoryOptimizer::TrajectoryOptimizer(std::shared_ptr<const model::Model> model,
                                         const TrajoptOptions& options)
    : model_(std::move(model)),
      options_(options),
      goal_(*model_),
      simulator_(model_, sim::CqdcOptions::FromTask(model_->task())),
      builder_(model_, LocalModelOptions{options.model, options.randomized}) {
  CheckTrajoptOptions(options_);
}

double TrajectoryOptimizer::KappaAt(int iteration) const {
  const double kappa_start =
      options_.kappa_start > 0 ? options_.kappa_start : model_->task().sim.kappa;
  const double kappa_end = options_.kappa_end > 0 ? options_.kappa_end : kappa_start;
  const int n = options_.kappa_iterations > 0 ? options_.kappa_iterations : options_.max_iterations;
  const double fraction = n <= 1 ? 1.0 : std::min(1.0, static_cast<double>(iteration) / (n - 1));
  return kappa_start * std::pow(kappa_end / kappa_start, fraction);
}

sim::RolloutResult TrajectoryOptimizer::Rollout(const Eigen::VectorXd& q0,
                                                const std::vector<Eigen::VectorXd>& inputs) {
  sim::RolloutResult rollout;
  rollout.q.push_back(q0);
  const int nr = model_->nq_r(), nq_o = model_->nq_o();
  const double bound = options_.max_command_offset;
  for (size_t t = 0; t < inputs.size(); ++t) {
    Eigen::VectorXd u = inputs[t];
    if (bound > 0) {
      const Eigen::VectorXd q_r = rollout.q.back().segment(nq_o, nr);
      u = q_r + (u - q_r).cwiseMax(-bound).cwiseMin(bound);
    }
    const sim::StepResult& step = simulator_.Step(rollout.q.back(), u);
    if (step.status != sim::StepStatus::kSolved) {
      rollout.status = step.status;
      rollout.failed_step = static_cast<int>(t);
      return rollout;
    }
    rollout.u.push_back(step.u);
    rollout.lambda.push_back(step.lambda);
    rollout.q.push_back(step.q_next);
  }
  return rollout;
}

double TrajectoryOptimizer::Cost(const std::vector<Eigen::VectorXd>& q,
                                 const std::vector<Eigen::VectorXd>& u,
                                 const Eigen::VectorXd& u_prev) const {
  const int T = static_cast<int>(u.size());
  double cost = goal_.Cost(q[static_cast<size_t>(T)]);
  for (int t = 1; t < T; ++t)
    cost += options_.running_weight * goal_.Cost(q[static_cast<size_t>(t)]);
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd& previous = t == 0 ? u_prev : u[static_cast<size_t>(t - 1)];
    cost += options_.input_weight * (u[static_cast<size_t>(t)] - previous).squaredNorm();
  }
  return cost;
}

const opt::SolveResult& TrajectoryOptimizer::SolveSubproblem(const opt::ConicProblem& problem,
                                                             double time_limit_s, bool warm,
                                                             int* iterations) {
  if (conic_.HasStructure(problem)) {
    conic_.UpdateData(problem);
    conic_.set_time_limit_s(time_limit_s);
  } else {
    opt::SolverOptions solver = options_.solver;
    solver.time_limit_s = time_limit_s;
    conic_.Setup(problem, solver);
    warm = false;
  }
  *iterations = 0;
  if (warm && options_.warm_start) {
    warm_x_ = conic_.result().x;
    warm_s_ = conic_.result().s;
    warm_y_ = conic_.result().y;
    const opt::SolveResult& solution = conic_.Solve(warm_x_, warm_s_, warm_y_);
    *iterations = solution.iterations;
    if (solution.status == opt::SolveStatus::kSolved ||
        solution.status == opt::SolveStatus::kTimeLimit) {
      return solution;
    }
    // The cold retry gets what is left of the time limit.
    conic_.set_time_limit_s(std::max(0.0, time_limit_s - solution.solve_time_s));
  }
  const opt::SolveResult& solution = conic_.Solve();
  *iterations += solution.iterations;
  return solution;
}

TrajoptResult TrajectoryOptimizer::Solve(const Eigen::VectorXd& q0, const Eigen::VectorXd& u_prev,
                                         const std::vector<Eigen::VectorXd>& u_guess) {
  const Clock::time_point start = Clock::now();
  const int T = options_.horizon;
  model_->CheckConfiguration(q0, "q0");
  model_->CheckCommand(u_prev, "u_prev");
  std::vector<Eigen::VectorXd> u = u_guess;
  u.resize(static_cast<size_t>(std::min<int>(T, static_cast<int>(u.size()))));
  while (static_cast<int>(u.size()) < T) u.push_back(u.empty() ? u_prev : u.back());
  for (size_t t = 0; t < u.size(); ++t) model_->CheckCommand(u[t], "u_guess");

  TrajoptResult result;
  sim::RolloutResult rollout = Rollout(q0, u);
  result.q = rollout.q;
  result.u = rollout.u;
  result.lambda = rollout.lambda;
  if (rollout.status != sim::StepStatus::kSolved) {
    result.status = TrajoptStatus::kRolloutFailed;
    result.time_s = SecondsSince(start);
    return result;
  }
  double cost = Cost(rollout.q, rollout.u, u_prev);
  result.initial_cost = result.cost = cost;
  double epsilon = options_.trust_radius;
  std::vector<LocalModel> models(static_cast<size_t>(T));
  double models_kappa = -1.0;
  bool models_current = false;
  result.status = TrajoptStatus::kMaxIterations;
  Eigen::SparseMatrix<double> P_cost;
  Eigen::VectorXd c_cost;
  bool warm_available = false;  // conic_ holds a solution of this Solve's previous subproblem.
  int accepted = 0;
  for (int i = 0; i < options_.max_iterations; ++i) {
    if (cost <= options_.cost_tolerance) {
      result.status = TrajoptStatus::kConverged;
      break;
    }
    const double elapsed = SecondsSince(start);
    if (elapsed >= options_.time_limit_s) {
      result.status = TrajoptStatus::kTimeLimit;
      break;
    }
    TrajoptIteration iteration;
    iteration.cost = cost;
    iteration.trust_radius = epsilon;
    iteration.kappa = KappaAt(i);
    Clock::time_point phase = Clock::now();
    if (!models_current || iteration.kappa != models_kappa) {
      for (int t = 0; t < T; ++t) {
        models[static_cast<size_t>(t)] = builder_.Build(
            result.q[static_cast<size_t>(t)], result.u[static_cast<size_t>(t)], iteration.kappa);
      }
      models_current = true;
      models_kappa = iteration.kappa;
    }
    for (const LocalModel& local : models) iteration.invalid_models += local.valid ? 0 : 1;
    iteration.model_time_s = SecondsSince(phase);

    phase = Clock::now();
    const opt::ConicProblem problem = BuildTrajoptSubproblem(
        *model_, goal_, options_, models, result.q, result.u, u_prev, epsilon, &P_cost, &c_cost);
    const double time_limit_s = std::max(
        1e-3, std::min(options_.solver.time_limit_s, options_.time_limit_s - SecondsSince(start)));
    const opt::SolveResult& solution =
        SolveSubproblem(problem, time_limit_s, warm_available, &iteration.solver_iterations);
    warm_available = solution.status == opt::SolveStatus::kSolved;
    iteration.solve_time_s = SecondsSince(phase);
    iteration.solver_status = opt::ToString(solution.status);
    iteration.candidate_cost = std::numeric_limits<double>::quiet_NaN();
    if (solution.status != opt::SolveStatus::kSolved) {
      iteration.predicted_cost = iteration.ratio = std::numeric_limits<double>::quiet_NaN();
      epsilon *= options_.shrink_factor;
      result.iterations.push_back(iteration);
      if (progress_) progress_(i, iteration, SecondsSince(start));
      if (epsilon < options_.min_trust_radius) {
        result.status = TrajoptStatus::kSubproblemFailed;
        break;
      }
      continue;
    }
    const Eigen::VectorXd& x = solution.x;
    iteration.predicted_cost =
        cost + 0.5 * x.dot(P_cost.selfadjointView<Eigen::Upper>() * x) + c_cost.dot(x);
    const double predicted_decrease = cost - iteration.predicted_cost;
    if (predicted_decrease <= options_.relative_decrease_tolerance * std::max(1.0, cost)) {
      result.iterations.push_back(iteration);
      if (progress_) progress_(i, iteration, SecondsSince(start));
      result.status = TrajoptStatus::kConverged;
      break;
    }

    phase = Clock::now();
    std::vector<Eigen::VectorXd> candidate(static_cast<size_t>(T));
    double max_step = 0.0;
    for (int t = 0; t < T; ++t) {
      const Eigen::VectorXd step = x.segment(t * model_->nq_r(), model_->nq_r());
      max_step = std::max(max_step, step.norm());
      candidate[static_cast<size_t>(t)] = result.u[static_cast<size_t>(t)] + step;
      model_->ClampCommand(candidate[static_cast<size_t>(t)]);
    }
    sim::RolloutResult trial = Rollout(q0, candidate);
    iteration.rollout_time_s = SecondsSince(phase);
    if (trial.status == sim::StepStatus::kSolved) {
      iteration.candidate_cost = Cost(trial.q, trial.u, u_prev);
      iteration.ratio = (cost - iteration.candidate_cost) / predicted_decrease;
    } else {
      iteration.ratio = -std::numeric_limits<double>::infinity();
    }
    iteration.accepted = trial.status == sim::StepStatus::kSolved &&
                         iteration.candidate_cost < cost &&
                         iteration.ratio >= options_.accept_ratio;
    if (iteration.accepted) {
      result.q = std::move(trial.q);
      result.u = std::move(trial.u);
      result.lambda = std::move(trial.lambda);
      cost = result.cost = iteration.candidate_cost;
      models_current = false;
    }
    if (!iteration.accepted || iteration.ratio < options_.shrink_ratio) {
      epsilon *= options_.shrink_factor;
    } else if (iteration.ratio > options_.grow_ratio && max_step >= 0.99 * epsilon) {
      epsilon = std::min(options_.max_trust_radius, epsilon * options_.grow_factor);
    }
    result.iterations.push_back(iteration);
    if (progress_) progress_(i, iteration, SecondsSince(start));
    accepted += iteration.accepted ? 1 : 0;
    if (options_.max_accepted_iterations > 0 && accepted >= options_.max_accepted_iterations) {
      break;  // kMaxIterations (or kConverged below).
    }
    if (epsilon < options_.min_trust_radius) {
      result.status = TrajoptStatus::kTrustRegionCollapsed;
      break;
    }
  }
  // The last iteration's accepted step may have reached the tolerance.
  if (result.status == TrajoptStatus::kMaxIterations && cost <= options_.cost_tolerance) {
    result.status = TrajoptStatus::kConverged;
  }
  result.time_s = SecondsSince(start);
  return result;
}

}  // namespace contactplan::plan
