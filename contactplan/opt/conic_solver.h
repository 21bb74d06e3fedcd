// contactplan/opt/conic_solver.h
//
// Primal-dual interior-point solver for the conic program of conic_problem.h,
//
//   (P)  minimize ½ xᵀPx + cᵀx  s.t.  Ax + s = b, s ∈ K;     (D)  maximize −½ xᵀPx − bᵀy  s.t.
//                                                                 Px + Aᵀy + c = 0, y ∈ K,
//
// with K a product of zero, nonnegative, second-order, rotated second-order and PSD (svec) cones.
//
// Method. Homogeneous embedding with quadratic objective (as in Clarabel): iterates (x, z, s, τ, κ)
// with s, z ∈ int K, τ, κ > 0 follow the central path of
//
//   Px + Aᵀz + cτ = 0,   Ax + s − bτ = 0,   xᵀPx/τ + cᵀx + bᵀz + κ = 0,   s ∘ z = μe,  τκ = μ,
//
// μ = (sᵀz + τκ)/(ν + 1). τ → 0 with κ > 0 signals infeasibility: bᵀz < 0 gives a certificate of
// primal infeasibility (Aᵀz = 0, z ∈ K*), cᵀx < 0 one of dual infeasibility (Px = 0, Ax + s = 0).
// Each iteration linearizes with Nesterov–Todd scaling W (W z = W⁻ᵀ s = λ, see cones.h), takes a
// Mehrotra predictor (σ = 0) and corrector (σ = (1 − α_aff)³, second-order term
// (W⁻ᵀΔs_aff) ∘ (WΔz_aff)) step, and solves each direction from two solves with the quasi-definite
//
//   K = [ P    Aᵀ ]    (kkt.h: dense reduced LDLᵀ for small problems, the normal equations
//       [ A   −H  ],    M = P + AᵀH⁻¹A for PSD-dominated ones, CHOLMOD LDLᵀ with AMD of the
//                       reduced or the full matrix otherwise; static + dynamic regularization
//                       and iterative refinement against K).
//
// On the normal-equations path, whose H is typically very ill-conditioned near a solution, the
// direction takes Δs from the linearized primal row (Δs = −f r_z + bΔτ − AΔx) instead of from
// the complementarity row, iterative refinement measures the z rows of K in the NT-scaled frame
// (W⁻ᵀ(r_z − AΔx) + WΔz), and feasibility is measured against the data alone (SolverOptions).
//
// Infeasible method (normal-equations path with P = 0 and no zero cone, i.e. SDP-dominated
// problems such as SDPA files). In the embedding the user-unit residuals are the internal ones
// divided by τ, and τ falls to 1e-3…1e-5 on problems whose solution is large against the
// iterate, so the solve error that enters every direction (times Δτ) is amplified by 1/τ; one
// step length for primal and dual also lets the worse side hold the better one back. These
// problems are therefore first solved, as CSDP and SDPT3 do, without the embedding (τ ≡ 1, no
// κ): from x = 0, s = 10β e, z = 10α e (CSDP's start, α = ν max_j (1 + |c_j|)/(1 + ‖a_j‖),
// β = (1 + max(max_j ‖a_j‖, ‖b‖))/√ν on the equilibrated data, a_j = column j of A), each
// iteration solves, with r_x = Aᵀz + c, r_z = Ax + s − b and u = λ \ d_s,
//
//   AᵀΔz = −r_x,   AΔx + Δs = −r_z,   W⁻ᵀΔs + WΔz = −u
//   ⇒  M Δx = −r_x + AᵀW⁻¹(u − W⁻ᵀ r_z),  M = AᵀW⁻¹W⁻ᵀA,
//      Δs = −r_z − AΔx,  WΔz = −W⁻ᵀΔs − u,  Δz = W⁻¹(WΔz),
//
// for the Mehrotra predictor (d_s = λ∘λ) and corrector (d_s = λ∘λ + (W⁻ᵀΔs_a)∘(WΔz_a) − σμe,
// μ = sᵀz/ν, σ = (μ_a/μ)^q, μ_a = (s + α_p Δs_a)ᵀ(z + α_d Δz_a)/ν, q = max(1, 3 min(α_p, α_d)²)
// as SDPT3), and steps x, s by α_p and z by α_d, each min(1, γ × the step to the boundary),
// γ = 0.9 + 0.09 min(α_p, α_d) of the predictor. A full primal step makes Ax + s = b hold to
// rounding; a full dual step leaves Aᵀz + c at the accuracy of the solve. That accuracy is what
// the method is built around: the scalings are applied one factor at a time (never H⁻¹ =
// W⁻¹W⁻ᵀ, whose entries grow like 1/μ), Δx is refined against the residual −r_x − AᵀΔz of the
// direction as computed (each correction by conjugate gradients on M v = AᵀW⁻¹W⁻ᵀA v with the
// LDLᵀ factor of M as preconditioner), and after each step a dual clean-up with the same
// scaling, z ← z + W⁻¹W⁻ᵀA δx, M δx = −(Aᵀz + c), removes the residual left by the (large)
// direction's rounding; it is taken only when W z + W⁻ᵀA δx stays interior with margin γ = step
// fraction. Infeasibility: the certificate tests below are applied to the iterate itself (bᵀz < 0
// with ‖Aᵀz‖ ≤ tol_infeas·(−bᵀz), and likewise for x); when the method ends any other way than
// solved or time_limit (max_iterations, a step shorter than min_step, a failed factorization, or
// an iterate grown by 1e12, the sign of an infeasible problem), the solve starts over with the
// homogeneous embedding, whose result is returned (so infeasible problems get the embedding's
// certificates). Each method gets max_iterations; SolveResult::iterations counts both.
//
// Data are Ruiz-equilibrated (x = D x̂, s = E⁻¹ ŝ, y = E ŷ / c_s, E constant on each cone) and
// rotated cones mapped to second-order ones by (t₁, t₂, u) ↦ ((t₁ + t₂)/√2, (t₁ − t₂)/√2, u) before
// solving.
//
// Derivatives (Agrawal et al., "Differentiating through a cone program", 2019). At a solution,
// with v = y − s, the complementarity conditions s, y ∈ K, sᵀy = 0 read y = Π_K(v), s = Π_K(v) − v,
// so a data perturbation (dP, dA, db, dc) moves the solution by
//
//   [ P   Aᵀ DΠ    ] [dx]   [ −dc − dP x − dAᵀ y ]
//   [ A   DΠ − I   ] [dv] = [  db − dA x          ],     dy = DΠ dv,  ds = (DΠ − I) dv,
//
// DΠ = DΠ_K(v) (cones.h, ProjectionJacobian); this is the forward derivative (JVP). The adjoint
// (VJP) of output gradients (g_x, g_y, g_s) solves the transposed system for (w_x, w_y) = M⁻ᵀ (g_x,
// DΠ g_y + (DΠ − I) g_s) and returns
//
//   ∂ℓ/∂c = −w_x,  ∂ℓ/∂b = w_y,  ∂ℓ/∂A = −(y w_xᵀ + w_y xᵀ),  ∂ℓ/∂P = −½ (w_x xᵀ + x w_xᵀ) (sym.),
//
// restricted to the patterns of A and of P's upper triangle (an upper entry (i, j), i < j, stands
// for both P_ij and P_ji and gets the sum). The map is differentiable where strict complementarity
// holds; M is formed once per solution on the equilibrated data and LU-factored (dense or sparse,
// as the KKT path), and every JVP / VJP afterwards is one pair of triangular solves.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

#include "contactplan/opt/conic_problem.h"

namespace contactplan::opt {

enum class SolveStatus {
  kSolved,
  kPrimalInfeasible,
  kDualInfeasible,
  kMaxIterations,
  kTimeLimit,
  kNumericalError
};

// "solved", "primal_infeasible", "dual_infeasible", "max_iterations", "time_limit",
// "numerical_error".
const char* ToString(SolveStatus status);

enum class KktMethod {
  // Normal equations when P = 0 and the PSD cones hold at least half of the m rows (SDPA files: a
  // PSD cone would be a dense p(p+1)/2 block of the sparse matrix, and the dense path would scale
  // every column of A by W⁻ᵀ); otherwise dense when n + m ≤ dense_max_dimension; beyond, the
  // sparse reduced matrix when its upper triangle has no more entries than the full one's, the
  // full sparse matrix otherwise.
  kAuto,
  kDense,   // Reduced dense LDLᵀ (kkt.h, DenseKkt); no heap allocation per iteration.
  kSparse,  // CHOLMOD LDLᵀ of the full KKT matrix (kkt.h, SparseKkt).
  // Schur complement M = P + Aᵀ H⁻¹ A (n × n, plus zero-cone rows) assembled from the sparse
  // columns of A, dense LDLᵀ (kkt.h, NormalKkt).
  kNormalEquations,
  // DenseKkt's reduced matrix [P + A_Iᵀ H_I⁻¹ A_I, A_0ᵀ; A_0, −δI] kept sparse, CHOLMOD LDLᵀ
  // (kkt.h, SparseNormalKkt).
  kSparseNormal,
};

struct SolverOptions {
  // Optimality: |p − d| ≤ tol_gap_abs or |p − d| / max(1, min(|p|, |d|)) ≤ tol_gap_rel, and
  // ‖Ax + s − b‖∞ ≤ tol_feas·max(1, ‖b‖∞ + ‖x‖∞ + ‖s‖∞),
  // ‖Px + Aᵀy + c‖∞ ≤ tol_feas·max(1, ‖c‖∞ + ‖x‖∞ + ‖y‖∞) (original, unequilibrated data); on the
  // normal-equations path (KktMethod) against the data alone, max(1, ‖b‖∞) and max(1, ‖c‖∞), and
  // evaluated both on the internal iterate and on (x, s, y) as returned (SolveResult's residuals),
  // so that a huge x whose A x cannot be evaluated to the tolerance is not reported solved.
  double tol_gap_abs = 1e-8;
  double tol_gap_rel = 1e-8;
  double tol_feas = 1e-8;
  // Infeasibility: with bᵀy = −1, ‖Aᵀy‖∞ ≤ tol_infeas·max(1, ‖y‖∞) (primal infeasible); with
  // cᵀx = −1, ‖Px‖∞ ≤ tol_infeas·max(1, ‖x‖∞) and ‖Ax + s‖∞ ≤ tol_infeas·max(1, ‖x‖∞ + ‖s‖∞)
  // (dual).
  double tol_infeas = 1e-8;
  int max_iterations = 100;    // Interior-point iterations before kMaxIterations (per method:
                               // the infeasible method, then the embedding; see above).
  double time_limit_s = 60.0;  // Wall time of one Solve before kTimeLimit (checked after the
                               // factorization and after each step of an iteration).
  int verbosity = 0;           // 0: silent; 1: one line per iteration on stderr (infeasible
                               // method: τ/κ column = α_d, step = α_p), numbered from 0 by
                               // each method, with a line where the embedding takes over.

  bool equilibrate = true;                // Ruiz equilibration of [P Aᵀ; A 0] and cost scaling.
  int equilibrate_iterations = 10;        // Ruiz passes.
  double equilibrate_min_scaling = 1e-4;  // Bounds on every diagonal scaling factor.
  double equilibrate_max_scaling = 1e4;

  double static_regularization = 1e-8;         // δ on the diagonal of the KKT matrix (dense
                                               // path without zero-cone rows: only when the
                                               // unregularized P + GᵀG is singular, kkt.h).
  double dynamic_regularization_eps = 1e-13;   // Pivots with |d| below this (or wrong sign)...
  double dynamic_regularization_delta = 2e-7;  // ...are replaced by ±this (dense path).
  int refinement_max_iterations = 10;          // Iterative refinement passes per KKT solve.
  double refinement_reltol = 1e-13;            // Stop refining when ‖residual‖∞ ≤ abstol +
  double refinement_abstol = 1e-12;            // reltol·‖rhs‖∞, or (dense and sparse paths)
  double refinement_stop_ratio = 5.0;          // when a pass shrinks it by less than this factor.

  double step_fraction = 0.99;  // Fraction of the step to the cone boundary.
  double min_step = 1e-10;      // A step shorter than this ends the solve (kNumericalError).
  KktMethod kkt_method = KktMethod::kAuto;
  int dense_max_dimension = 400;  // kAuto threshold on n + m.
  // Warm start: every cone of s0 and y0 is shifted to λ_min ≥ warm_start_margin·max(1, ‖·‖∞).
  double warm_start_margin = 1e-3;
};

// Every field equal (a solver set up with `a` solves as one set up with `b`).
bool operator==(const SolverOptions& a, const SolverOptions& b);

struct SolveResult {
  SolveStatus status = SolveStatus::kNumericalError;
  // kSolved (and kMaxIterations / kTimeLimit / kNumericalError: the last iterate x/τ, s/τ, z/τ):
  // the solution. kPrimalInfeasible: y is the certificate, normalized to bᵀy = −1 (Aᵀy ≈ 0,
  // y ∈ K*); x and s are NaN. kDualInfeasible: x, s with cᵀx = −1 (Px ≈ 0, Ax + s ≈ 0, s ∈ K);
  // y is NaN.
  Eigen::VectorXd x, s, y;
  // ½xᵀPx + cᵀx and −½xᵀPx − bᵀy (+∞ both when primal infeasible, −∞ both when dual infeasible).
  double primal_objective = 0.0, dual_objective = 0.0;
  double gap = 0.0;  // |primal − dual| (NaN on a certificate).
  // ‖Ax + s − b‖∞ and ‖Px + Aᵀy + c‖∞; on kPrimalInfeasible primal_residual = ‖Aᵀy‖∞, on
  // kDualInfeasible dual_residual = max(‖Px‖∞, ‖Ax + s‖∞) (the certificate residuals), the other
  // NaN.
  double primal_residual = 0.0, dual_residual = 0.0;
  int iterations = 0;
  double solve_time_s = 0.0;

  std::string summary() const;
};

// A perturbation of the problem data (forward mode) or the gradient of a loss with respect to it
// (adjoint mode). dP: n×n upper triangle; dA: m×n. In forward mode any pattern is accepted and an
// empty matrix or vector (size 0) means zero; in adjoint mode dP and dA come on the patterns of the
// problem's P and A.
struct ConicDerivative {
  Eigen::SparseMatrix<double> dP;
  Eigen::SparseMatrix<double> dA;
  Eigen::VectorXd db;
  Eigen::VectorXd dc;
};

// Directional derivative of the solution (forward) or output gradient (adjoint input).
struct ConicSolutionDerivative {
  Eigen::VectorXd dx, dy, ds;
};

// k forward derivatives side by side: column j of dx (n×k), dy and ds (m×k) for perturbation j.
struct ConicSolutionDerivatives {
  Eigen::MatrixXd dx, dy, ds;
};

class ConicSolver {
 public:
  ConicSolver();
  ~ConicSolver();
  ConicSolver(ConicSolver&&) noexcept;
  ConicSolver& operator=(ConicSolver&&) noexcept;

  // Validates the options and the problem and analyses its sparsity and cone structure; throws
  // io::InputError naming the field: an option out of its range (SolverOptions' field, e.g.
  // "step_fraction"), or "P", "A", "b", "c", "cones" on inconsistent dimensions, NaN/inf data, a P
  // with entries below the diagonal, or malformed cones.
  void Setup(const ConicProblem& problem, const SolverOptions& options);
  // New numerical values with the sparsity patterns and cones given to Setup (no symbolic work, no
  // heap allocation in the dense path); throws io::InputError when the structure differs
  // (HasStructure is false).
  void UpdateData(const ConicProblem& problem);
  // True when `problem` has the cones and the (compressed) sparsity patterns of P and A given to
  // Setup, i.e. when UpdateData accepts its structure; false before Setup. Costs O(nnz) compares.
  bool HasStructure(const ConicProblem& problem) const;
  // SolverOptions::time_limit_s for the later solves (e.g. what remains of an outer budget);
  // throws io::InputError for a negative or NaN time.
  void set_time_limit_s(double seconds);

  const SolveResult& Solve();  // Cold start.
  // Warm start from a guess in the problem's coordinates (e.g. a previous solution); s0 and y0 are
  // pushed into the interior of K (SolverOptions::warm_start_margin).
  const SolveResult& Solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& s0,
                           const Eigen::VectorXd& y0);
  const SolveResult& result() const;

  // Forward derivative (JVP) at the last kSolved solution: (dx, dy, ds) for a data perturbation.
  // Throws std::logic_error when the last solve did not end kSolved, std::runtime_error when the
  // derivative system M is singular there (the solution map is not differentiable: strict
  // complementarity fails, or the solution is not unique).
  ConicSolutionDerivative Derivative(const ConicDerivative& perturbation);
  // k forward derivatives at once for perturbations of b and c (columns of db, m×k, and dc, n×k;
  // a matrix with no columns means zero): one multi-column solve with the factor of M. A
  // perturbation of A or P enters as dc + dAᵀy + dP x and db − dA x (M's right-hand side above).
  // On the dense path, later calls with the same k at the same solution reuse every buffer (of
  // `out` too) and allocate nothing. Throws as Derivative; io::InputError (field "dc" or "db") for
  // wrong sizes or non-finite values.
  void Derivatives(const Eigen::MatrixXd& dc, const Eigen::MatrixXd& db,
                   ConicSolutionDerivatives* out);
  // Adjoint derivative (VJP): the gradient of ℓ with respect to (P, A, b, c) given
  // (∂ℓ/∂x, ∂ℓ/∂y, ∂ℓ/∂s); an empty vector means zero.
  ConicDerivative AdjointDerivative(const ConicSolutionDerivative& gradient);

  // True when Setup chose (or was told to use) the dense KKT path.
  bool uses_dense_kkt() const;
  // The KKT path Setup chose (never kAuto).
  KktMethod kkt_method() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot convenience: Setup + Solve.
SolveResult Solve(const ConicProblem& problem, const SolverOptions& options = {});

}  // namespace contactplan::opt
