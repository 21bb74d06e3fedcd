// contactplan/sim/exact_step.h
//
// The exact (unsmoothed) quasi-dynamic step of step_problem.h through the conic solver (opt/):
//
//   icecream:  minimize ½ vᵀQv − τᵀv  s.t.  J v + e ∈ K₁ × … × K_{n_c}   (second-order cones),
//   pyramid:   minimize ½ vᵀQv − τᵀv  s.t.  G v ≤ e                       (a QP),
//
// posed as  min ½xᵀPx + cᵀx, Ax + s = b, s ∈ K  with x = v, P = Q, c = −τ and (A, b) = (−J, e) or
// (G, e). Stationarity Qv − τ = Jᵀy makes the conic dual y the contact impulse in cone coordinates
// (icecream λ = y; pyramid λ_i = μ_i Σ_j β_ij [1; d_ij] with β = y, as in barrier_step.h).
//
// Derivatives differentiate the conic program's optimality conditions at the solution (the conic
// solver's forward derivative): for a tangent (∂τ, ∂φ, ∂Jc) the data move by dc = −∂τ, db = ∂e,
// dA = −∂J (icecream) or ∂G (pyramid). They are exact away from contact-mode switches.
#pragma once

#include <Eigen/Core>

#include "contactplan/opt/conic_solver.h"
#include "contactplan/sim/barrier_step.h"
#include "contactplan/sim/step_problem.h"

namespace contactplan::sim {

struct ExactStepOptions {
  ConeModel cone = ConeModel::kIcecream;
  opt::SolverOptions conic;  // Tolerances and caps of the interior-point solver.
  // Start the interior-point solver from the previous solve's (x, s, y) when that solve ended
  // kSolved and the structure (cone form, contact and velocity counts) is unchanged, instead of
  // its cold start. The step then depends on the previous call within the solver's tolerances.
  bool warm_start = false;
};

struct ExactStepResult {
  opt::SolveStatus status = opt::SolveStatus::kNumericalError;
  Eigen::VectorXd v;       // v*.
  Eigen::VectorXd lambda;  // n_c (1 + d): [μ f_n; f_t] per contact.
  int iterations = 0;
};

// Per-thread solver state: keeps the conic solver's symbolic analysis while the number of contacts
// and the conic options stay the same.
class ExactStepSolver {
 public:
  // Throws io::InputError for invalid problem data (ValidateStepProblem).
  const ExactStepResult& Solve(const StepProblem& problem, const ExactStepOptions& options);
  // Forgets the previous solution (ExactStepOptions::warm_start): the next Solve starts cold.
  void ClearWarmStart() { has_warm_start_ = false; }
  // ∂v*/∂p and ∂λ/∂p at the last kSolved solve of `problem`; false when it did not solve or is
  // not differentiable there (a singular derivative system: a contact with zero gap and zero
  // impulse, where the step switches between modes). Throws io::InputError for a tangent that
  // does not fit `problem` (ValidateTangent).
  bool Differentiate(const StepProblem& problem, const StepProblemTangent& tangent,
                     StepDerivatives* derivatives);

 private:
  void Assemble(const StepProblem& problem, ConeModel cone);

  opt::ConicSolver solver_;
  opt::ConicProblem conic_;
  ConeModel cone_ = ConeModel::kIcecream;
  opt::SolverOptions setup_options_;  // The conic options of the last Setup.
  int setup_rows_ = -1, setup_cols_ = -1;
  bool setup_ = false;
  bool has_warm_start_ = false;
  Eigen::VectorXd x0_, s0_, y0_;  // The last kSolved solution (warm start).
  Eigen::MatrixXd constraint_;    // J (icecream) or G (pyramid).
  Eigen::VectorXd rhs_;           // e.
  ExactStepResult result_;
  Eigen::MatrixXd dc_, db_, dconstraint_;  // Differentiate: the data's tangent columns.
  opt::ConicSolutionDerivatives solution_;
};

}  // namespace contactplan::sim
