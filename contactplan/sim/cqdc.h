// contactplan/sim/cqdc.h
//
// The convex quasi-dynamic contact (CQDC) step q+ = f(q, u) on a task's Model (DESIGN.md, "The CQDC
// step"; REFERENCES.md §1). At (q, u), with u clamped to the robot's joint limits:
//
//   v* = argmin_v ½ vᵀ Q v − τᵀ v   s.t.  J_i v + e_i ∈ K_i  for every contact candidate i,
//   Q = blkdiag(ε M_o, h² K_r),   τ = [ h τ_g,o ; h K_r (u − q_r) ],   q+ = q ⊕ h v*,
//
// where M_o is the objects' block of the mass matrix, τ_g,o the gravity generalized force on the
// objects (the robot is gravity-compensated by its controller), and the quasi-dynamic
// regularization
//
//   ε = min(h² K_r) / (mass_scale · max diag(M_o))
//
// (the reference implementation's rule; mass_scale = 0 freezes the objects: v_o = 0 and only the
// robot moves, constrained by the contacts that have a robot side). Contacts come from
// contact::ContactQuery; J_i = [nᵀJ_c/μ; t1ᵀJ_c (; t2ᵀJ_c)], e_i = [φ/(μh), 0 (, 0)], with one
// tangent for planar tasks (contacts whose normal leaves the x-y plane cannot change under planar
// motion and are not part of the planar model).
//
// Modes: barrier-smoothed (sim/barrier_step.h, weight κ) or exact (the SOCP, or the pyramid QP,
// through the conic solver). Contact impulses λ_i are reported in cone coordinates [μ f_n; f_t].
//
// Derivatives at the solution: B = ∂q+/∂u, A = ∂q+/∂q (nq × nq, acting on tangent directions of
// unit quaternions: A = (D_q E + D_v ∂v*/∂δ) E⁺, with δ the velocity-space perturbation q ⊕ δ), and
// ∂λ/∂u. In A, ∂φ/∂δ = nᵀJ_c and ∂τ/∂δ = −h K_r on the robot block; the ∂J/∂q term is included on
// request (by central differences of the contact Jacobians; one-sided for a contact that the
// contact query finds on one side only, beyond the detection distance on the other) and τ_g,o, M_o
// are held fixed.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/contact/contact_query.h"
#include "contactplan/model/model.h"
#include "contactplan/sim/barrier_step.h"
#include "contactplan/sim/exact_step.h"
#include "contactplan/sim/step_problem.h"

namespace contactplan::sim {

struct CqdcOptions {
  model::StepMode mode = model::StepMode::kSmoothed;
  double mass_scale = 1.0;     // ≥ 0; 0 freezes the objects.
  bool include_dJ_dq = false;  // Add the ∂J/∂q term to A (costs 2 n_v contact evaluations).
  double dJ_dq_step = 1e-6;    // Central-difference step for ∂J/∂q.
  // Smoothed mode: the previous Step's v*, when that solve converged, is offered to the Newton
  // solver as a start candidate (SolveBarrierStep's v_guess; the start is the strictly feasible
  // candidate of lowest F). Consecutive steps of a rollout or of MPC are close, so this saves
  // Newton steps. Exact mode: the interior-point solver starts from the previous step's solution
  // when the contact count is unchanged (it sets exact.warm_start). The step then depends on the
  // previous call within the solver's tolerance (the same v* to O(λ) or the conic tolerances, not
  // bit for bit), so it is off by default; randomized smoothing always turns it off, so that its
  // samples stay bit-identical for any thread count.
  bool warm_start = false;
  // Smoothed mode: κ, cone form, Newton caps (the simulator turns check_entries off: it builds
  // each step problem from checked q and u).
  BarrierOptions barrier;
  ExactStepOptions exact;  // Exact mode: cone form, conic-solver options.

  // The task's sim section: mode, cone, κ, mass_scale.
  static CqdcOptions FromTask(const model::TaskSpec& task);
};

enum class StepStatus {
  kSolved,           // The step problem was solved to tolerance.
  kMaxIterations,    // The solver hit its iteration cap; q_next is the last iterate.
  kInfeasible,       // No velocity satisfies the contact constraints (deep penetration).
  kNumericalFailure  // The solver failed; q_next is q.
};
const char* ToString(StepStatus status);

struct StepResult {
  StepStatus status = StepStatus::kNumericalFailure;
  std::string solver_status;  // The underlying solver's own status.
  int iterations = 0;
  Eigen::VectorXd u;       // The command after clamping to joint limits.
  Eigen::VectorXd v;       // v* (n_v).
  Eigen::VectorXd q_next;  // q+ (n_q).
  Eigen::VectorXd lambda;  // (1 + d) per contact: [μ f_n; f_t] impulses.
  int tangent_dim = 2;     // d.
  bool has_derivatives = false;
  Eigen::MatrixXd A;           // ∂q+/∂q (n_q × n_q).
  Eigen::MatrixXd B;           // ∂q+/∂u (n_q × n_r).
  Eigen::MatrixXd dlambda_du;  // ∂λ/∂u (n_c (1 + d) × n_r).
};

// One simulator per thread; it shares the immutable Model and ContactQuery.
class CqdcSimulator {
 public:
  CqdcSimulator(std::shared_ptr<const model::Model> model, const CqdcOptions& options);
  CqdcSimulator(std::shared_ptr<const model::Model> model,
                std::shared_ptr<const contact::ContactQuery> query, const CqdcOptions& options);

  // Throws io::InputError for q/u of the wrong length or with non-finite entries; solver failures
  // are reported in the status. The result is valid until the next call.
  const StepResult& Step(const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& u, bool with_derivatives = false);

  // The barrier weight κ of later smoothed steps (CqdcOptions::barrier.kappa), e.g. along a κ
  // annealing schedule; throws io::InputError unless finite and > 0.
  void set_kappa(double kappa);
  // Forgets the previous step's solution (CqdcOptions::warm_start): the next Step starts cold.
  void ClearWarmStart() {
    has_warm_start_ = false;
    exact_solver_.ClearWarmStart();
  }

  const contact::ContactSet& contacts() const { return contacts_; }  // Of the last step.
  const StepProblem& problem() const { return problem_; }            // Of the last step.
  // The indices into contacts() of the contacts the last step models, in the order of its
  // λ blocks: contact used_contacts()[k] has the impulse λ[(1 + d) k … (1 + d) k + d]. Left out
  // are, for planar steps, the contacts whose normal leaves the plane and, with frozen objects,
  // those without a robot side.
  const std::vector<int>& used_contacts() const { return used_contacts_; }
  const model::Model& model() const { return *model_; }
  const std::shared_ptr<const model::Model>& model_ptr() const { return model_; }
  const std::shared_ptr<const contact::ContactQuery>& query() const { return query_; }
  const CqdcOptions& options() const { return options_; }

 private:
  // Fills problem_ (and the per-contact maps) at (q, u_clamped).
  void BuildProblem(const Eigen::Ref<const Eigen::VectorXd>& q);
  // Solves problem_; fills result_.v, lambda, status. Returns whether derivatives are available.
  bool Solve();
  void ComputeDerivatives(const Eigen::Ref<const Eigen::VectorXd>& q);
  // result_.A, B and dlambda_du from ∂v/∂(u, δ) and ∂λ/∂u in derivatives_ (D_q_, D_v_ filled).
  void AssembleDerivatives(const Eigen::Ref<const Eigen::VectorXd>& q);
  // The contact-frame Jacobian rows [nᵀ; t1ᵀ; t2ᵀ] J_c of contacts[indices[k]] (zero rows where
  // indices[k] < 0), n_c (1 + d) × decision variables. With `reference`, t1 is the reference
  // contact's (reference[used_contacts_[k]]) projected onto the plane normal to n, t2 = n × t1.
  void FillContactRows(const contact::ContactSet& contacts, const std::vector<int>& indices,
                       const contact::ContactSet* reference, Eigen::Ref<Eigen::MatrixXd> Jc) const;
  // Derivatives of v* and λ along the tangent (dispatch on mode).
  bool Differentiate(const StepProblemTangent& tangent, StepDerivatives* derivatives);

  std::shared_ptr<const model::Model> model_;
  std::shared_ptr<const contact::ContactQuery> query_;
  CqdcOptions options_;
  model::Data data_;
  Eigen::VectorXd q_, u_;  // Step's q and u (unclamped), copied: they may alias result_.
  contact::ContactSet contacts_;
  contact::ContactSet perturbed_contacts_;
  std::vector<bool> clamped_;       // Commands moved onto a joint limit (∂/∂u = 0).
  std::vector<int> used_contacts_;  // Indices into contacts_ that enter the model.
  bool frozen_objects_ = false;
  int num_decision_ = 0;  // n_v, or n_r with frozen objects.
  StepProblem problem_;
  BarrierWorkspace barrier_workspace_;
  BarrierResult barrier_result_;
  Eigen::VectorXd warm_start_v_;  // v* of the last converged smoothed solve (num_decision_).
  bool has_warm_start_ = false;
  ExactStepSolver exact_solver_;
  StepResult result_;
  std::vector<mjtNum> jacp_;  // 3 × nv_mj subtree-COM Jacobian.
  // Derivative scratch.
  Eigen::MatrixXd M_;
  std::vector<model::ObjectJacobianBlocks> object_jacobians_;  // One per object.
  Eigen::MatrixXd X_obj_;       // The object velocity columns of X (AssembleDerivatives).
  StepProblemTangent tangent_;  // Columns: u (n_r), then δ (n_v).
  // The same tangent transposed (rows: u, then δ), for the smoothed step without ∂Jc/∂q.
  StepProblemTangentTransposed tangent_t_;
  StepDerivatives derivatives_;
};

}  // namespace contactplan::sim
