// contactplan/sim/barrier_step.h
//
// Barrier-smoothed quasi-dynamic step (DESIGN.md, "The CQDC step"; notation of step_problem.h):
//
//   v* = argmin_v F(v),   F(v) = κ (½ vᵀ Q v − τᵀ v) + Σ_i ψ_i(v),
//     icecream:  ψ_i = −log(w_i0² − ‖w_it‖²),        w_i = J_i v + e_i,
//     pyramid:   ψ_i = −Σ_j log(e_ij − G_ij v).
//
// Internally both barriers are evaluated on the contact-frame velocity u_i = Jc_i v + [φ_i/h; 0]:
// icecream −log(u_in² − μ_i² ‖u_it‖²) + 2 log μ_i, pyramid −Σ_j log(u_in + μ_i d_ijᵀ u_it).
// For d = 1 the two objectives differ by the constant 2 Σ log μ_i: same minimizer, same dual.
//
// Solver: damped Newton with a Cholesky factorization in reversed variable order, restricted to
// the Hessian's envelope (the object velocities, first in v, are eliminated last). Start: the best
// (in F) strictly feasible one of v = 0, v = Q⁻¹τ and an optional guess of the caller's, else
// phase 1 (below). Each step solves H Δv = −∇F and stops when the Newton decrement
// λ² = −∇Fᵀ Δv satisfies λ²/2 < tol (then F(v) − F(v*) ≈ λ²/2). Backtracking keeps iterates
// strictly feasible and requires F(v + t Δv) ≤ F(v) − α t λ²; in the quadratically convergent
// phase λ ≤ (1 − 2α)/4, where this provably holds for the full step (F is self-concordant), the
// full step is taken on feasibility alone, so that tol is not limited by rounding in F.
//
// κ continuation solves for κ_k = κ_0 2^k, κ_0 = 1, from the start, each stage warm-starting the
// next, the last at κ itself: by default only when Newton stalls at κ (iteration cap or failed
// line search). Large κ with the icecream cone typically stalls (κ ≳ 10³ on random 22-DoF,
// 16-contact problems): iterates pressed against the curved cone boundary crawl along it. There
// kAlways saves the direct attempt (≈ 5 Newton steps per doubling instead of 50 + that).
//
// Phase 1: minimize s over (v, s) with every margin shifted, u_in + s (s < 0: v strictly
// feasible), by the barrier method on  t s + ½ vᵀ Q v − Σ_i ψ_i(u_i + s e_n)  (the Q term keeps v
// bounded), from v = 0, s_0 = 1 − min_i margin_i(0), with t_0 = ν / s_0 and t multiplied by 10
// per stage; ν = 2 n_c (icecream) or n_d n_c (pyramid) is the barrier parameter and
// margin_i = u_in − μ_i ‖u_it‖ (icecream) or u_in − μ_i ‖u_it‖_∞ (pyramid). It returns the first
// iterate with s < 0, and reports kInfeasibleStart once the central point at t has s ≥ 0 and
// ν/t < phase1_tol: then no v has all margins above phase1_tol (1 + vᵀ Q v / (2ν)).
//
// Implied dual: f_i = −∇_u ψ_i / κ (contact-frame impulse), λ_i = [μ_i f_in ; f_it], i.e.
//   icecream  λ_i = (2/κ) [w_i0 ; −w_it] / (w_i0² − ‖w_it‖²),
//   pyramid   λ_i = μ_i Σ_j β_ij [1 ; d_ij]  with the row multipliers β_ij = 1/(κ (e_ij − G_ij v)),
// and Q v − τ = Σ_i J_iᵀ λ_i at v*, up to the reported stationarity residual ‖∇F‖_∞ / κ.
//
// Derivatives (implicit function theorem on ∇F(v*; p) = 0, reusing the final Cholesky factor of
// H = ∇²F(v*)): for data depending on parameters p, with ∇ψ_i, ∇²ψ_i taken w.r.t. u_i,
//
//   H ∂v*/∂p = κ ∂τ/∂p − Σ_i [ (∂Jc_i/∂p)ᵀ ∇ψ_i + Jc_iᵀ ∇²ψ_i (∂Jc_i/∂p v* + [∂φ_i/∂p / h; 0]) ],
//   ∂f_i/∂p = −(1/κ) ∇²ψ_i ∂u_i/∂p,   ∂u_i/∂p = Jc_i ∂v*/∂p + ∂Jc_i/∂p v* + [∂φ_i/∂p / h; 0],
//
// so ∂v*/∂τ = κ H⁻¹ and ∂λ_i/∂p = diag(μ_i, 1, …) ∂f_i/∂p. In the cone forms' terms: ∂e_i0/∂p =
// ∂φ_i/∂p / (μ_i h) and ∂J_i/∂p = diag(1/μ_i, 1, …) ∂Jc_i/∂p. Q and μ are treated as constants.
//
// Allocation: a BarrierWorkspace holds every buffer. After the first call with given sizes (n_v,
// n_c, d and, for derivatives, the numbers of parameters k and k_λ), SolveBarrierStep and
// ComputeBarrierStepDerivatives do not allocate, provided the result objects are reused too.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/sim/step_problem.h"

namespace contactplan::sim {

enum class ContinuationMode {
  kNever,    // Solve at κ only.
  kOnStall,  // Solve at κ; if Newton stalls, re-solve along κ = 1, 2, 4, …, κ.
  kAlways,   // Solve along κ = 1, 2, 4, …, κ directly.
};

struct BarrierOptions {
  ConeModel cone = ConeModel::kIcecream;  // Friction-cone form.
  double kappa = 100.0;  // κ > 0: barrier weight; larger is closer to the exact (unsmoothed) step.
  int max_newton_iterations = 50;       // Newton steps per κ stage (and per phase-1 stage), ≥ 1.
  double newton_decrement_tol = 1e-12;  // Stop when λ²/2 < this (> 0); derivatives inherit O(λ).
  double armijo_fraction = 0.4;         // α ∈ (0, 0.5): sufficient-decrease fraction.
  double backtracking_factor = 0.5;     // β ∈ (0, 1): step shrink factor.
  int max_line_search_steps = 30;       // Backtracking steps per Newton step, ≥ 1.
  ContinuationMode continuation = ContinuationMode::kOnStall;
  double phase1_tol = 1e-9;  // Phase 1 reports infeasible below this margin (> 0).
  // Validate every entry of τ, Q, Jc and φ (finite, Q symmetric) and, in the derivatives that
  // follow on the same workspace, of the tangent: O(size) scans that a caller building both from
  // validated inputs (CqdcSimulator) may skip. Sizes, μ and the options are always checked. The
  // caller then guarantees a symmetric Q; a non-finite entry of τ, φ or Jc ends the solve in a
  // failure status (kNumericalFailure or kInfeasibleStart), one of Q in the io::InputError of its
  // positive-definiteness check.
  bool check_entries = true;
};

enum class BarrierStatus {
  kConverged,         // λ²/2 < newton_decrement_tol at κ.
  kMaxIterations,     // A Newton stage reached max_newton_iterations (after any continuation).
  kLineSearchFailed,  // No acceptable step within max_line_search_steps (after any continuation).
  kInfeasibleStart,   // Phase 1 found no strictly feasible v (certified, or its caps were reached).
  kNumericalFailure,  // The Newton Hessian was not numerically positive definite, or F not finite.
};

const char* ToString(BarrierStatus status);

struct BarrierResult {
  BarrierStatus status = BarrierStatus::kNumericalFailure;
  // The last strictly feasible iterate (v* when converged); NaN when status is kInfeasibleStart.
  Eigen::VectorXd v;
  // n_c (1 + d): per contact λ_i = [μ_i f_in ; f_it] at v (NaN when kInfeasibleStart).
  Eigen::VectorXd lambda;
  // Pyramid only: n_c n_d row multipliers β_ij = 1/(κ (e_ij − G_ij v)); else empty.
  Eigen::VectorXd beta;
  // κ of the returned iterate (options.kappa unless continuation stopped early).
  double kappa = 0.0;
  double objective = 0.0;         // F(v).
  double newton_decrement = 0.0;  // λ²/2 at v.
  // ‖Q v − τ − Σ_i J_iᵀ λ_i‖_∞ = ‖∇F(v)‖_∞ / κ.
  double stationarity_residual = 0.0;
  int newton_iterations = 0;    // Newton steps taken (all κ stages).
  int phase1_iterations = 0;    // Newton steps taken in phase 1 (0: a trivial start sufficed).
  int continuation_stages = 0;  // κ stages solved by continuation (0: none was needed).

  // One line: status, iterations, decrement, residual.
  std::string Summary() const;
};

// Per-thread buffers of the solver; reuse one per thread across steps.
class BarrierWorkspace {
 public:
  BarrierWorkspace();
  ~BarrierWorkspace();
  BarrierWorkspace(BarrierWorkspace&&) noexcept;
  BarrierWorkspace& operator=(BarrierWorkspace&&) noexcept;
  BarrierWorkspace(const BarrierWorkspace&) = delete;
  BarrierWorkspace& operator=(const BarrierWorkspace&) = delete;

  struct Buffers;  // Defined in barrier_step.cc.
  Buffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

// Solves one step. `v_guess` (optional, e.g. the previous step's v*) is a third start candidate
// next to v = 0 and v = Q⁻¹τ: the start is the strictly feasible candidate with the lowest F.
// Throws io::InputError for invalid data (ValidateStepProblem; Q not positive definite; v_guess
// of the wrong size or not finite) or options (κ ≤ 0 or not finite, tolerances ≤ 0,
// α ∉ (0, 0.5), β ∉ (0, 1), caps < 1). Solver failures are reported in result->status.
void SolveBarrierStep(const StepProblem& problem, const BarrierOptions& options,
                      BarrierWorkspace* workspace, BarrierResult* result,
                      const Eigen::VectorXd* v_guess = nullptr);

// Derivatives of the problem data along k parameters p (column c: ∂/∂p_c).
struct StepProblemTangent {
  Eigen::MatrixXd dtau;  // n_v × k: ∂τ/∂p.
  Eigen::MatrixXd dphi;  // n_c × k: ∂φ/∂p.
  // Empty (∂Jc/∂p dropped), or k matrices shaped like Jc: ∂Jc/∂p_c.
  std::vector<Eigen::MatrixXd> dJc;
};

struct StepDerivatives {
  Eigen::MatrixXd dv;  // n_v × k: ∂v*/∂p.
  // n_c (1 + d) × k_λ: ∂λ/∂p for the first k_λ parameters (cone coordinates, as
  // BarrierResult::lambda).
  Eigen::MatrixXd dlambda;
};

// ∂v*/∂p for all k parameters and ∂λ/∂p for the first k_λ = num_dual_parameters of them (all k
// when negative; ∂λ/∂p costs an m × n_v by n_v × k_λ product) at the solution of the last
// SolveBarrierStep on `workspace`, which must have been called on the same `problem`. Returns
// false (and leaves `derivatives` untouched) unless that solve converged. Throws io::InputError if
// the tangent's sizes do not match the problem or it is not finite (checked when that solve's
// BarrierOptions::check_entries was set), or num_dual_parameters > k.
bool ComputeBarrierStepDerivatives(const StepProblem& problem, const StepProblemTangent& tangent,
                                   BarrierWorkspace* workspace, StepDerivatives* derivatives,
                                   int num_dual_parameters = -1);

// ∂τ/∂p and ∂φ/∂p transposed, without ∂Jc/∂p (one row per parameter).
struct StepProblemTangentTransposed {
  Eigen::MatrixXd dtau_t;  // k × n_v: (∂τ/∂p)ᵀ.
  Eigen::MatrixXd dphi_t;  // k × n_c: (∂φ/∂p)ᵀ.
};

// As above for the tangent {dtau_tᵀ, dphi_tᵀ, no ∂Jc/∂p}, without transposing it.
bool ComputeBarrierStepDerivatives(const StepProblem& problem,
                                   const StepProblemTangentTransposed& tangent,
                                   BarrierWorkspace* workspace, StepDerivatives* derivatives,
                                   int num_dual_parameters = -1);

// Throws io::InputError (field "dtau", "dphi", "dJc"; "dtau_t", "dphi_t") unless the tangent fits
// `problem`: for k parameters dtau n_v × k, dphi n_c × k and dJc empty or k matrices shaped like
// Jc (transposed: dtau_t k × n_v, dphi_t k × n_c), with finite entries when `check_entries`. The
// step solvers' derivatives (here and ExactStepSolver::Differentiate) check their tangent so.
void ValidateTangent(const StepProblem& problem, const StepProblemTangent& tangent,
                     bool check_entries = true);
void ValidateTangent(const StepProblem& problem, const StepProblemTangentTransposed& tangent,
                     bool check_entries = true);

// F(v) as defined above (+∞ if v is not strictly feasible, then gradient and Hessian are
// untouched); fills ∇F and ∇²F when non-null. Validates like SolveBarrierStep. For tests and
// diagnostics: allocates.
double EvaluateBarrierObjective(const StepProblem& problem, ConeModel cone, double kappa,
                                const Eigen::VectorXd& v, Eigen::VectorXd* gradient,
                                Eigen::MatrixXd* hessian);

}  // namespace contactplan::sim
