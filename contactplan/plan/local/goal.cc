#include "contactplan/plan/local/goal.h"

#include <algorithm>
#include <cmath>

#include "contactplan/io/error.h"

namespace contactplan::plan {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double angle) {
  double a = std::fmod(angle + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

// L(a) with a ⊗ b = L(a) b, quaternions [w, x, y, z].
Eigen::Matrix4d LeftMultiplication(const Eigen::Vector4d& a) {
  Eigen::Matrix4d L;
  L << a[0], -a[1], -a[2], -a[3],  //
      a[1], a[0], -a[3], a[2],     //
      a[2], a[3], a[0], -a[1],     //
      a[3], -a[2], a[1], a[0];
  return L;
}

}  // namespace

ObjectGoal::ObjectGoal(const model::Model& model) {
  const model::TaskSpec& task = model.task();
  if (!task.goal) throw task.FieldError("goal", "a goal for the planner");
  const model::GoalSpec& goal = *task.goal;
  const std::string body =
      goal.object.empty() && task.objects.size() == 1 ? task.objects[0] : goal.object;
  object_ = model.FindObject(body);
  if (object_ == nullptr) {
    throw task.FieldError("goal.object", "an object of the task (got '" + body + "')");
  }
  planar_ = object_->kind == model::ObjectKind::kPlanar;
  position_tolerance_m_ = goal.position_tolerance_m;
  orientation_tolerance_deg_ = goal.orientation_tolerance_deg;
  const Eigen::VectorXd start = model.q_start().segment(object_->q_index, object_->nq);
  target_ = start;
  const int np = planar_ ? 2 : 3;
  if (goal.position) {
    if (static_cast<int>(goal.position->size()) != np) {
      throw task.FieldError("goal.position",
                            std::to_string(np) + " coordinates for object '" + body + "'");
    }
    for (int i = 0; i < np; ++i) target_[i] = (*goal.position)[static_cast<size_t>(i)];
  }
  if (planar_) {
    if (goal.quaternion) {
      throw task.FieldError("goal.quaternion", "yaw for the planar object '" + body + "'");
    }
    if (goal.yaw) target_[2] = *goal.yaw;
  } else if (goal.quaternion || goal.yaw) {
    Eigen::Vector4d quat;
    if (goal.quaternion) {
      for (int i = 0; i < 4; ++i) quat[i] = (*goal.quaternion)[static_cast<size_t>(i)];
    } else {
      quat << std::cos(*goal.yaw / 2), 0, 0, std::sin(*goal.yaw / 2);
    }
    target_.tail(4) = quat.normalized();
  }
  const double tol_p = std::max(position_tolerance_m_, 1e-9);
  const double tol_theta = std::max(orientation_tolerance_deg_ * kPi / 180.0, 1e-9);
  weight_.resize(residual_size());
  weight_.head(np).setConstant(1.0 / (tol_p * tol_p));
  weight_.tail(residual_size() - np).setConstant(1.0 / (tol_theta * tol_theta));
}

void ObjectGoal::Linearize(const Eigen::VectorXd& q_bar, Eigen::VectorXd* r,
                           Eigen::MatrixXd* C) const {
  const int i0 = object_->q_index;
  r->resize(residual_size());
  C->setZero(residual_size(), q_bar.size());
  if (planar_) {
    r->head(2) = q_bar.segment(i0, 2) - target_.head(2);
    (*r)[2] = Wrap(q_bar[i0 + 2] - target_[2]);
    C->block(0, i0, 3, 3).setIdentity();
    return;
  }
  r->head(3) = q_bar.segment(i0, 3) - target_.head(3);
  C->block(0, i0, 3, 3).setIdentity();
  Eigen::Vector4d goal_inverse = target_.tail(4);
  goal_inverse.tail(3) *= -1.0;
  const Eigen::Matrix4d L = LeftMultiplication(goal_inverse);
  const Eigen::Vector4d quat = q_bar.segment(i0 + 3, 4);
  const double s = (L.row(0).dot(quat) >= 0.0) ? 1.0 : -1.0;
  C->block(3, i0 + 3, 3, 4) = 2.0 * s * L.bottomRows(3);
  r->tail(3) = C->block(3, i0 + 3, 3, 4) * quat;
}

Eigen::VectorXd ObjectGoal::Residual(const Eigen::VectorXd& q) const {
  Eigen::VectorXd r;
  Eigen::MatrixXd C;
  Linearize(q, &r, &C);
  return r;
}

double ObjectGoal::Cost(const Eigen::VectorXd& q) const {
  const Eigen::VectorXd r = Residual(q);
  return r.dot(weight_.cwiseProduct(r));
}

PoseError ObjectGoal::Error(const Eigen::VectorXd& q) const {
  const int i0 = object_->q_index;
  PoseError error;
  if (planar_) {
    error.position_m = (q.segment(i0, 2) - target_.head(2)).norm();
    error.orientation_deg = std::abs(Wrap(q[i0 + 2] - target_[2])) * 180.0 / kPi;
    return error;
  }
  error.position_m = (q.segment(i0, 3) - target_.head(3)).norm();
  Eigen::Vector4d goal_inverse = target_.tail(4);
  goal_inverse.tail(3) *= -1.0;
  const Eigen::Vector4d relative =
      LeftMultiplication(goal_inverse) * q.segment(i0 + 3, 4).normalized();
  error.orientation_deg =
      2.0 * std::atan2(relative.tail(3).norm(), std::abs(relative[0])) * 180.0 / kPi;
  return error;
}

bool ObjectGoal::Reached(const Eigen::VectorXd& q, double scale) const {
  const PoseError error = Error(q);
  return error.position_m <= scale * position_tolerance_m_ &&
         error.orientation_deg <= scale * orientation_tolerance_deg_;
}

}  // namespace contactplan::plan
