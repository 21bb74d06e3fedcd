// contactplan/plan/local/trajopt.h
//
// Trust-region trajectory optimization on local models of the CQDC step (DESIGN.md, "Local model
// and planning"). The true cost of inputs u_{0:T−1} from q_0 is that of their rollout q_{t+1} =
// f(q_t, u_t) through the task's CQDC step (its sim section: mode, κ),
//
//   J(u) = ‖r(q_T)‖²_W + w_run Σ_{t=1}^{T−1} ‖r(q_t)‖²_W + Σ_{t=0}^{T−1} ‖u_t − u_{t−1}‖²_R,
//
// with r the goal residual (goal.h), R = w_u I and u_{−1} the command applied before u_0. Rollouts
// limit the commanded offset from the robot's configuration, |u_t,j − q_r,t,j| ≤ b (the stiffness
// controller's force, and the per-step robot motion; b = max_command_offset, 0: no limit), by
// clipping u_t; the subproblem carries the same bound linearized. Each
// iteration linearizes at the current rollout (q̄, ū): at every knot a local model (local_model.h)
// gives A_t, B_t, λ̄_t, B_λ,t, and ONE conic program in x = (δu_0 … δu_{T−1}, δq_1 … δq_T) is
// solved,
//
//   min  J_lin(δu, δq) + w_prox ‖δu‖²
//   s.t. δq_{t+1} = A_t δq_t + B_t δu_t   (δq_0 = 0)            zero cone
//        lo ≤ ū_t + δu_t ≤ hi             (limited joints)       nonnegative orthant
//        |ū_t + δu_t − q̄_r,t − δq_r,t| ≤ b  (b > 0)                nonnegative orthant
//        (ε, δu_t) ∈ Q^{1+n_r}             (‖δu_t‖ ≤ ε)          second-order cones
//        λ̄_t,i + B_λ,t,i δu_t ∈ Q^{1+d}    (motion set only)      second-order cones,
//
// (a contact's cone is left out when ‖δu_t‖ ≤ ε already implies it: λ̄_0 − ‖B_λ,0‖ ε ≥ ‖λ̄_t‖ +
// ‖B_λ,t‖ ε, typical of contacts that are far from touching),
// J_lin being J with r(q_t) replaced by r(q̄_t) + C_t δq_t and u_t by ū_t + δu_t (the model is exact
// at δ = 0: its constant terms are the rollout's q̄_{t+1}). The candidate ū + δu is rolled out; with
// the actual decrease ΔJ = J(ū) − J(ū + δu) and the predicted one ΔJ_pred = J(ū) − J_lin(δ),
// ρ = ΔJ / ΔJ_pred. The step is accepted when ΔJ > 0 and ρ ≥ accept_ratio (so every accepted
// iteration decreases the true cost); ε is multiplied by shrink_factor when ρ < shrink_ratio or the
// step is rejected, and by grow_factor (up to max) when ρ > grow_ratio and some ‖δu_t‖ reached ε.
// With max_accepted_iterations > 0 the method also stops after that many accepted steps.
// κ annealing: iteration i builds smoothed models at κ_i = κ_s (κ_e/κ_s)^{min(1, i/(n_κ−1))}
// (κ_e < κ_s anneals downward: with max_accepted_iterations = 1, an MPC step tries the stiffest
// model first and a smoother one only after a rejected step).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "contactplan/model/model.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/plan/local/goal.h"
#include "contactplan/plan/local/local_model.h"
#include "contactplan/sim/cqdc.h"
#include "contactplan/sim/rollout.h"

namespace contactplan::plan {

struct TrajoptOptions {
  int horizon = 10;  // T knots (steps of the task's h).
  LocalModelKind model = LocalModelKind::kMotionSet;
  int max_iterations = 20;          // Trust-region iterations (each one conic solve).
  int max_accepted_iterations = 0;  // Stop after this many accepted steps (0: no limit).
  double time_limit_s = 30.0;       // Wall time of one Solve.
  double trust_radius = 0.05;       // Initial ε on each ‖δu_t‖ [rad or m].
  double min_trust_radius = 1e-4;   // Below this the method stops (kTrustRegionCollapsed).
  double max_trust_radius = 0.5;
  double accept_ratio = 0.1;   // ρ needed to accept a step.
  double shrink_ratio = 0.25;  // ρ below this shrinks ε.
  double grow_ratio = 0.75;    // ρ above this (and ε active) grows ε.
  double shrink_factor = 0.5;
  double grow_factor = 2.0;
  double cost_tolerance = 1e-3;               // Stop when J ≤ this (kConverged).
  double relative_decrease_tolerance = 1e-4;  // Stop when ΔJ_pred ≤ this · max(1, J) (kConverged).
  double running_weight = 0.1;                // w_run on the goal residual of inner knots.
  double input_weight = 1.0;          // w_u on ‖u_t − u_{t−1}‖² [1/rad² or 1/m²].
  double proximal_weight = 0.0;       // w_prox on ‖δu‖².
  double max_command_offset = 0.03;   // b [rad or m]; 0: no limit.
  double kappa_start = 0.0;           // κ_s of the smoothed models; 0: the task's κ.
  double kappa_end = 0.0;             // κ_e; 0: κ_s (no annealing).
  int kappa_iterations = 0;           // n_κ; 0: max_iterations.
  sim::RandomizedOptions randomized;  // kRandomized: samples, σ, seed, threads.
  opt::SolverOptions solver;          // The conic subproblem (its own caps and status).
  // Start each subproblem's interior-point solve from the previous iteration's solution (same
  // cones and patterns; a warm solve that fails other than by the time limit is repeated cold).
  bool warm_start = true;
};

// Throws io::InputError("", "planner.<key>", expected) for the first option out of its range or
// not finite.
void CheckTrajoptOptions(const TrajoptOptions& options);

enum class TrajoptStatus {
  kConverged,             // J ≤ cost_tolerance or the predicted decrease fell below tolerance.
  kMaxIterations,         // max_iterations, or max_accepted_iterations accepted steps, reached.
  kTimeLimit,             // time_limit_s reached.
  kTrustRegionCollapsed,  // ε < min_trust_radius after rejected steps.
  kRolloutFailed,         // The initial rollout did not solve (the result holds its prefix).
  kSubproblemFailed,      // The conic subproblem did not solve at the smallest trust radius.
};
// "converged", "max_iterations", "time_limit", "trust_region_collapsed", "rollout_failed",
// "subproblem_failed".
const char* ToString(TrajoptStatus status);

struct TrajoptIteration {
  double cost = 0.0;            // J at the start of the iteration.
  double predicted_cost = 0.0;  // J_lin(δ) of the subproblem solution.
  double candidate_cost = 0.0;  // J(ū + δu) (NaN when the subproblem or the rollout failed).
  double ratio = 0.0;           // ρ.
  double trust_radius = 0.0;    // ε used.
  double kappa = 0.0;           // κ of the smoothed models.
  bool accepted = false;
  std::string solver_status;  // The conic solver's status.
  int solver_iterations = 0;
  int invalid_models = 0;  // Knots whose step or derivatives failed (modelled as A = I, B = 0).
  double model_time_s = 0.0, solve_time_s = 0.0, rollout_time_s = 0.0;
};

struct TrajoptResult {
  TrajoptStatus status = TrajoptStatus::kRolloutFailed;
  std::vector<Eigen::VectorXd> u;       // u_0 … u_{T−1} (clamped to joint limits).
  std::vector<Eigen::VectorXd> q;       // Their rollout q_0 … q_T.
  std::vector<Eigen::VectorXd> lambda;  // Impulses of each rollout step.
  double initial_cost = 0.0, cost = 0.0;
  std::vector<TrajoptIteration> iterations;
  double time_s = 0.0;

  std::string summary() const;
};

// Called after every iteration (for progress lines).
using TrajoptProgress =
    std::function<void(int iteration, const TrajoptIteration& info, double elapsed_s)>;

class TrajectoryOptimizer {
 public:
  // Throws io::InputError when the task has no usable goal or an option is out of range.
  TrajectoryOptimizer(std::shared_ptr<const model::Model> model, const TrajoptOptions& options);

  // Optimizes from q0 with the initial guess `u_guess` (horizon entries; shorter guesses are
  // padded with their last entry, or with u_prev when empty); u_prev is u_{−1}.
  TrajoptResult Solve(const Eigen::VectorXd& q0, const Eigen::VectorXd& u_prev,
                      const std::vector<Eigen::VectorXd>& u_guess);

  // Called after every iteration of later Solve calls; empty to stop.
  void SetProgress(TrajoptProgress progress) { progress_ = std::move(progress); }

  // Rollout of `inputs` from q0 through the task's step with the command-offset clipping; the
  // returned u are the clipped, joint-limited commands.
  sim::RolloutResult Rollout(const Eigen::VectorXd& q0, const std::vector<Eigen::VectorXd>& inputs);

  // J of a trajectory (q_0 … q_T, u_0 … u_{T−1}).
  double Cost(const std::vector<Eigen::VectorXd>& q, const std::vector<Eigen::VectorXd>& u,
              const Eigen::VectorXd& u_prev) const;

  const ObjectGoal& goal() const { return goal_; }
  const TrajoptOptions& options() const { return options_; }
  sim::CqdcSimulator* simulator() { return &simulator_; }

 private:
  double KappaAt(int iteration) const;
  // Solves `problem` on conic_ (UpdateData when it keeps conic_'s structure, else Setup), warm
  // from conic_'s last solution when `warm`, the structure is kept and options_.warm_start; a
  // warm solve that fails other than by the time limit is repeated cold in the time left.
  // *iterations: the interior-point iterations of both attempts.
  const opt::SolveResult& SolveSubproblem(const opt::ConicProblem& problem, double time_limit_s,
                                          bool warm, int* iterations);

  std::shared_ptr<const model::Model> model_;
  TrajoptOptions options_;
  ObjectGoal goal_;
  sim::CqdcSimulator simulator_;  // The task's step: rollouts and the true cost.
  LocalModelBuilder builder_;
  TrajoptProgress progress_;
  // Reused across iterations and Solve calls while the subproblem keeps its cones and sparsity
  // patterns (no new ordering or symbolic analysis); UpdateData + Solve gives the same solution
  // as a fresh Setup + Solve.
  opt::ConicSolver conic_;
  Eigen::VectorXd warm_x_, warm_s_, warm_y_;
};

// The conic subproblem of one iteration, exposed for tests: the models at knots 0 … T−1 (built at
// q̄_t, ū_t), the rollout q̄_0 … q̄_T, ū, u_{−1} and ε. Variables x = (δu_0 … δu_{T−1}, δq_1 … δq_T).
// P_cost, c_cost receive the returned P, c without the proximal term, so that
// J_lin(x) = ½ xᵀ P_cost x + c_costᵀ x + J(ū). Entries of a knot's A or B, or of one contact's
// rows of B_λ, at most 1e-12 times the largest magnitude there are left out of the constraint
// matrix, so that rounding residue does not change its sparsity pattern (and with it the conic
// solver's symbolic analysis).
opt::ConicProblem BuildTrajoptSubproblem(
    const model::Model& model, const ObjectGoal& goal, const TrajoptOptions& options,
    const std::vector<LocalModel>& models, const std::vector<Eigen::VectorXd>& q_bar,
    const std::vector<Eigen::VectorXd>& u_bar, const Eigen::VectorXd& u_prev, double trust_radius,
    Eigen::SparseMatrix<double>* P_cost, Eigen::VectorXd* c_cost);

}  // namespace contactplan::plan
