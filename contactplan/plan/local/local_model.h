// contactplan/plan/local/local_model.h
//
// Local models of the CQDC step q+ = f(q, u) around a nominal (q̄, ū) (DESIGN.md, "Local model and
// planning"), all in the same affine form
//
//   q+ ≈ f̄ + A δq + B δu,        λ ≈ λ̄ + B_λ δu,
//
// with δq acting on tangent directions of unit quaternions (sim/cqdc.h) and λ the contact impulses
// in cone coordinates [μ f_n; f_t], (1 + d) per contact. The kinds differ in where (f̄, A, B, λ̄,
// B_λ) come from:
//
//   kExactTaylor      the exact step (SOCP / pyramid QP) and its active-set derivatives;
//   kSmoothedTaylor   the barrier-smoothed step at weight κ and its implicit-function derivatives;
//   kRandomized       f_ρ, B_ρ, λ_ρ, ∂λ_ρ/∂u of randomized smoothing of the exact step (first-order
//                     estimator, sim/randomized.h); A from the smoothed step at κ, which randomized
//                     smoothing in u does not provide;
//   kMotionSet        the smoothed Taylor model plus the contact trust region: the motion set
//
//     M_ε(q̄, ū) = { f̄ + B δu :  ‖δu‖ ≤ ε,  λ̄_i + B_λ,i δu ∈ K_i for every contact i },
//     K_i = { λ : λ_0 ≥ ‖λ_1:d‖ }   (μ λ_n ≥ ‖λ_t‖ in cone coordinates),
//
// an ellipsoid cut by the linearized friction cones, so that the model never predicts pulling.
// Only kMotionSet carries cone constraints; a planner imposes them on λ̄ + B_λ δu (trajopt.h).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "contactplan/model/model.h"
#include "contactplan/sim/cqdc.h"
#include "contactplan/sim/randomized.h"

namespace contactplan::plan {

enum class LocalModelKind { kMotionSet, kExactTaylor, kSmoothedTaylor, kRandomized };

// "motion_set", "exact_taylor", "smoothed_taylor", "randomized".
const char* ToString(LocalModelKind kind);
// Inverse of ToString; throws io::InputError(field) for any other name.
LocalModelKind ParseLocalModelKind(const std::string& name, const std::string& field);

struct LocalModel {
  LocalModelKind kind = LocalModelKind::kMotionSet;
  bool valid = false;             // False when the step or its derivatives failed at (q̄, ū).
  std::string status;             // The underlying step's status ("solved", …).
  Eigen::VectorXd q_bar, u_bar;   // The nominal (ū after clamping to joint limits).
  Eigen::VectorXd f_bar;          // f̄ (n_q).
  Eigen::MatrixXd A;              // n_q × n_q.
  Eigen::MatrixXd B;              // n_q × n_r.
  Eigen::VectorXd lambda_bar;     // λ̄ (n_c (1 + d)).
  Eigen::MatrixXd B_lambda;       // ∂λ/∂u (n_c (1 + d) × n_r).
  int tangent_dim = 1;            // d.
  bool cone_constraints = false;  // True for kMotionSet: λ̄ + B_λ δu must stay in the cones.

  int num_contacts() const { return static_cast<int>(lambda_bar.size()) / (1 + tangent_dim); }
  // f̄ + A δq + B δu.
  Eigen::VectorXd PredictNext(const Eigen::VectorXd& dq, const Eigen::VectorXd& du) const;
  // λ̄ + B_λ δu.
  Eigen::VectorXd PredictLambda(const Eigen::VectorXd& du) const;
  // min over contacts of λ_0 − ‖λ_1:d‖ for λ = λ̄ + B_λ δu (+∞ without contacts): ≥ 0 inside the
  // friction cones.
  double ConeMargin(const Eigen::VectorXd& du) const;
  // Whether ‖δu‖ ≤ ε alone keeps contact i's λ̄_i + B_λ,i δu in its cone (the cone constraint is
  // then redundant in the motion set): with B_0 the normal row and B_t the tangent rows of B_λ,i,
  //   λ̄_0 − ‖B_0‖ ε ≥ ‖λ̄_t‖ + ‖B_t‖_F ε   (‖B_t‖₂ ≤ ‖B_t‖_F),
  // typical of contacts far from touching (small λ̄ and B_λ).
  bool ConeImpliedByTrustRegion(int i, double epsilon) const;
  // ‖δu‖ ≤ ε and, for kMotionSet, ConeMargin(δu) ≥ −tolerance.
  bool InMotionSet(const Eigen::VectorXd& du, double epsilon, double tolerance = 1e-9) const;
};

struct LocalModelOptions {
  LocalModelKind kind = LocalModelKind::kMotionSet;
  sim::RandomizedOptions randomized;  // kRandomized: samples, σ, seed, threads.
};

// Builds local models on a task's Model. Keeps one smoothed simulator (its κ set per Build, so
// that κ annealing constructs nothing), one exact simulator and one randomized smoother; not
// thread-safe.
class LocalModelBuilder {
 public:
  // The simulators take the task's sim section (sim::CqdcOptions::FromTask) with the mode and κ
  // replaced as each kind needs; randomized options default to the task's σ and sample count.
  LocalModelBuilder(std::shared_ptr<const model::Model> model, const LocalModelOptions& options);

  // The local model at (q̄, ū); `kappa` is the barrier weight of the smoothed kinds (> 0).
  LocalModel Build(const Eigen::VectorXd& q_bar, const Eigen::VectorXd& u_bar, double kappa);

  const LocalModelOptions& options() const { return options_; }

 private:
  sim::CqdcSimulator* SmoothedSimulator(double kappa);

  std::shared_ptr<const model::Model> model_;
  std::shared_ptr<const contact::ContactQuery> query_;
  LocalModelOptions options_;
  std::unique_ptr<sim::CqdcSimulator> smoothed_;
  std::unique_ptr<sim::CqdcSimulator> exact_;
  std::unique_ptr<sim::RandomizedSmoother> randomized_;
};

}  // namespace contactplan::plan
