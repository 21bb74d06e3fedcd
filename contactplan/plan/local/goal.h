// contactplan/plan/local/goal.h
//
// The task's object goal as a residual r(q) of the object's coordinates, linear around a nominal:
//
//   planar object (x, y, θ):   r = (x − x_g, y − y_g, wrap(θ − θ_g)),           3 rows;
//   free object (p, quat):     r = (p − p_g, 2 s vec(quat_g⁻¹ ⊗ quat)),         6 rows,
//
// where wrap maps to (−π, π] and s = ±1 makes the scalar part of quat_g⁻¹ ⊗ quat nonnegative, so
// that ‖2 s vec(·)‖ = 2 sin(θ/2) for a rotation error θ. With the branch (2πk, s) fixed at q̄ both
// are linear in q: r(q̄ + δq) = r(q̄) + C δq, C selecting the object's coordinates (and, for the
// quaternion, the rows 1…3 of the left-multiplication matrix of quat_g⁻¹, times 2 s).
//
// Goal components the task leaves out (position, or yaw/quaternion) are the start's: the object is
// to stay where it started in that respect. The weight W = diag(1/tol_p², …, 1/tol_θ², …) makes
// rᵀ W r = 1 on a residual at the task's tolerances (tol_θ in radians).
#pragma once

#include <Eigen/Core>

#include "contactplan/model/model.h"

namespace contactplan::plan {

struct PoseError {
  double position_m = 0.0;       // ‖p − p_g‖ (2D for planar objects).
  double orientation_deg = 0.0;  // |wrap(θ − θ_g)| or the angle of quat_g⁻¹ ⊗ quat.
};

class ObjectGoal {
 public:
  // Throws io::InputError(task file, "goal") when the task has no goal or names no object of the
  // model.
  explicit ObjectGoal(const model::Model& model);

  int residual_size() const { return planar_ ? 3 : 6; }
  // r(q) on the branch chosen at q itself.
  Eigen::VectorXd Residual(const Eigen::VectorXd& q) const;
  // r(q̄) and C (residual_size × n_q) on the branch at q̄.
  void Linearize(const Eigen::VectorXd& q_bar, Eigen::VectorXd* r, Eigen::MatrixXd* C) const;
  // diag(W).
  const Eigen::VectorXd& weight() const { return weight_; }
  // rᵀ W r at q.
  double Cost(const Eigen::VectorXd& q) const;

  PoseError Error(const Eigen::VectorXd& q) const;
  // Within `scale` times the task's position and orientation tolerances.
  bool Reached(const Eigen::VectorXd& q, double scale = 1.0) const;

  const model::ObjectInfo& object() const { return *object_; }
  double position_tolerance_m() const { return position_tolerance_m_; }
  double orientation_tolerance_deg() const { return orientation_tolerance_deg_; }
  // Goal pose in the object's coordinates (planar: x, y, θ; free: p, quat w first).
  const Eigen::VectorXd& target() const { return target_; }

 private:
  const model::ObjectInfo* object_ = nullptr;
  bool planar_ = true;
  Eigen::VectorXd target_;
  Eigen::VectorXd weight_;
  double position_tolerance_m_ = 0.0, orientation_tolerance_deg_ = 0.0;
};

}  // namespace contactplan::plan
