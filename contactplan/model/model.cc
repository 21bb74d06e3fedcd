#include "contactplan/model/model.h"

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <set>

#include "contactplan/io/error.h"
#include "contactplan/model/mjcf_compat.h"

namespace contactplan::model {
namespace {

using io::InputError;

bool IsAxis(const mjtNum* axis, int k) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(axis[i] - (i == k ? 1.0 : 0.0)) > 1e-9) return false;
  }
  return true;
}

std::string JointName(const mjModel* m, int j) {
  const char* name = mj_id2name(m, mjOBJ_JOINT, j);
  return name ? name : "#" + std::to_string(j);
}

// M = 0, as one linear fill when M's columns are contiguous (Eigen fills a Ref column by column).
void SetZero(Eigen::Ref<Eigen::MatrixXd> M) {
  if (M.outerStride() == M.rows()) {
    Eigen::Map<Eigen::VectorXd>(M.data(), M.size()).setZero();
  } else {
    M.setZero();
  }
}

}  // namespace

Model::~Model() {
  if (mj_ != nullptr) mj_deleteModel(mj_);
}

std::shared_ptr<const Model> Model::Load(const TaskSpec& task) {
  std::shared_ptr<Model> model(new Model());
  model->task_ = task;
  model->mj_ = LoadMujocoModel(task.model_file);
  const mjModel* m = model->mj_;
  std::set<int> claimed;
  // Joint axes in the world frame at qpos0 (a planar object's joints must be world x, y, z: the
  // planar contact model works in the world x-y plane).
  const std::unique_ptr<mjData, void (*)(mjData*)> d0(mj_makeData(m), mj_deleteData);
  if (!d0) throw task.FieldError("model", "a model MuJoCo can allocate data for");
  mj_kinematics(m, d0.get());
  const auto world_axis = [&](int joint, int k) { return IsAxis(d0->xaxis + 3 * joint, k); };

  // Objects: a body whose own joints are a free joint or a slide-x, slide-y, hinge-z triple.
  for (size_t k = 0; k < task.objects.size(); ++k) {
    const std::string field = "objects[" + std::to_string(k) + "]";
    ObjectInfo info;
    info.body = task.objects[k];
    info.body_id = mj_name2id(m, mjOBJ_BODY, info.body.c_str());
    if (info.body_id < 0)
      throw task.FieldError(field, "no body named '" + info.body + "' in the model");
    const int b = info.body_id;
    const int first = m->body_jntadr[b];
    const int count = m->body_jntnum[b];
    if (count == 1 && m->jnt_type[first] == mjJNT_FREE) {
      info.kind = ObjectKind::kFree;
      info.nq = 7;
      info.nv = 6;
    } else if (count == 3 && m->jnt_type[first] == mjJNT_SLIDE && world_axis(first, 0) &&
               m->jnt_type[first + 1] == mjJNT_SLIDE && world_axis(first + 1, 1) &&
               m->jnt_type[first + 2] == mjJNT_HINGE && world_axis(first + 2, 2)) {
      info.kind = ObjectKind::kPlanar;
      info.nq = 3;
      info.nv = 3;
    } else {
      throw task.FieldError(
          field, "body '" + info.body +
                     "' must have a free joint or slide-x, slide-y, hinge-z joints (planar, world "
                     "axes)");
    }
    for (int j = first; j < first + count; ++j) claimed.insert(j);
    info.q_index = model->nq_o_;
    info.v_index = model->nv_o_;
    info.mass = m->body_subtreemass[b];
    const int qadr = m->jnt_qposadr[first];
    const int dadr = m->jnt_dofadr[first];
    for (int i = 0; i < info.nq; ++i) model->q_to_qpos_.push_back(qadr + i);
    for (int i = 0; i < info.nv; ++i) model->v_to_dof_.push_back(dadr + i);
    model->nq_o_ += info.nq;
    model->nv_o_ += info.nv;
    model->objects_.push_back(info);
  }

  // Robot: named hinge or slide joints.
  for (size_t k = 0; k < task.robot_joints.size(); ++k) {
    const std::string field = "robot.joints[" + std::to_string(k) + "]";
    RobotJointInfo joint;
    joint.name = task.robot_joints[k];
    joint.joint_id = mj_name2id(m, mjOBJ_JOINT, joint.name.c_str());
    if (joint.joint_id < 0)
      throw task.FieldError(field, "no joint named '" + joint.name + "' in the model");
    const int j = joint.joint_id;
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) {
      throw task.FieldError(field, "joint '" + joint.name + "' must be a hinge or slide joint");
    }
    if (!claimed.insert(j).second) {
      throw task.FieldError(field, "joint '" + joint.name + "' already belongs to an object");
    }
    joint.q_index = model->nq_o_ + static_cast<int>(k);
    joint.stiffness = task.stiffness[k];
    joint.limited = m->jnt_limited[j] != 0;
    joint.lower = m->jnt_range[2 * j];
    joint.upper = m->jnt_range[2 * j + 1];
    model->q_to_qpos_.push_back(m->jnt_qposadr[j]);
    model->v_to_dof_.push_back(m->jnt_dofadr[j]);
    model->robot_.push_back(joint);
  }
  for (int j = 0; j < m->njnt; ++j) {
    if (!claimed.count(j)) {
      throw task.FieldError(
          "robot.joints",
          "model joint '" + JointName(m, j) +
              "' belongs to neither the robot nor an object; list it in robot.joints "
              "or remove it from the model");
    }
  }

  const int nr = model->nq_r();
  model->K_r_.resize(nr);
  for (int i = 0; i < nr; ++i) model->K_r_[i] = model->robot_[i].stiffness;
  if (task.sim.gravity) {
    model->gravity_ =
        Eigen::Vector3d((*task.sim.gravity)[0], (*task.sim.gravity)[1], (*task.sim.gravity)[2]);
  } else {
    model->gravity_ = Eigen::Vector3d(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  }

  // Start configuration: qpos0, then the task's values.
  model->q_start_.resize(model->nq());
  model->FromQpos(m->qpos0, model->q_start_);
  for (const auto& [body, values] : task.start_objects) {
    const ObjectInfo* object = model->FindObject(body);
    const std::string field = "start.objects." + body;
    if (static_cast<int>(values.size()) != object->nq) {
      throw task.FieldError(
          field, "expected " + std::to_string(object->nq) +
                     (object->kind == ObjectKind::kFree ? " numbers [x, y, z, qw, qx, qy, qz]"
                                                        : " numbers [x, y, theta]") +
                     ", got " + std::to_string(values.size()));
    }
    for (int i = 0; i < object->nq; ++i) model->q_start_[object->q_index + i] = values[i];
  }
  if (!task.start_q_r.empty()) {
    for (int i = 0; i < nr; ++i) model->q_start_[model->nq_o_ + i] = task.start_q_r[i];
  }
  for (const ObjectInfo& object : model->objects_) {
    if (object.kind != ObjectKind::kFree) continue;
    const double norm = model->q_start_.segment<4>(object.q_index + 3).norm();
    if (norm < 1e-9) {
      throw task.FieldError("start.objects." + object.body, "quaternion must not be zero");
    }
  }
  model->NormalizeQuaternions(model->q_start_);
  for (int i = 0; i < nr; ++i) {
    const RobotJointInfo& joint = model->robot_[i];
    const double q = model->q_start_[model->nq_o_ + i];
    if (joint.limited && (q < joint.lower - 1e-9 || q > joint.upper + 1e-9)) {
      throw task.FieldError("start.q_r[" + std::to_string(i) + "]",
                            "joint '" + joint.name + "' start " + std::to_string(q) +
                                " outside its range [" + std::to_string(joint.lower) + ", " +
                                std::to_string(joint.upper) + "]");
    }
  }
  return model;
}

const ObjectInfo* Model::FindObject(const std::string& body) const {
  for (const ObjectInfo& object : objects_) {
    if (object.body == body) return &object;
  }
  return nullptr;
}

void Model::ToQpos(const Eigen::Ref<const Eigen::VectorXd>& q, double* qpos) const {
  for (int i = 0; i < mj_->nq; ++i) qpos[i] = mj_->qpos0[i];
  for (int i = 0; i < nq(); ++i) qpos[q_to_qpos_[i]] = q[i];
}

void Model::FromQpos(const double* qpos, Eigen::Ref<Eigen::VectorXd> q) const {
  for (int i = 0; i < nq(); ++i) q[i] = qpos[q_to_qpos_[i]];
}

void Model::Integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                      Eigen::Ref<Eigen::VectorXd> q_next) const {
  for (const ObjectInfo& object : objects_) {
    const int iq = object.q_index, iv = object.v_index;
    if (object.kind == ObjectKind::kPlanar) {
      q_next.segment<3>(iq) = q.segment<3>(iq) + dt * v.segment<3>(iv);
      continue;
    }
    q_next.segment<3>(iq) = q.segment<3>(iq) + dt * v.segment<3>(iv);
    const Eigen::Quaterniond quat(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
    const Eigen::Vector3d rotation = dt * v.segment<3>(iv + 3);
    const double angle = rotation.norm();
    Eigen::Quaterniond delta = Eigen::Quaterniond::Identity();
    if (angle > 0.0) delta = Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle));
    const Eigen::Quaterniond next = (quat * delta).normalized();
    q_next[iq + 3] = next.w();
    q_next[iq + 4] = next.x();
    q_next[iq + 5] = next.y();
    q_next[iq + 6] = next.z();
  }
  q_next.tail(nq_r()) = q.tail(nq_r()) + dt * v.tail(nq_r());
}

void Model::NormalizeQuaternions(Eigen::Ref<Eigen::VectorXd> q) const {
  for (const ObjectInfo& object : objects_) {
    if (object.kind == ObjectKind::kFree) q.segment<4>(object.q_index + 3).normalize();
  }
}

namespace {

// d(quat ⊗ [1; ω/2]) / dω = ½ G(quat), G = [−x −y −z; w −z y; z w −x; −y x w] (right
// multiplication), for quat = (w, x, y, z) at q[iq + 3 …].
Eigen::Matrix<double, 4, 3> QuatRate(const Eigen::Ref<const Eigen::VectorXd>& q, int iq) {
  const double w = q[iq + 3], x = q[iq + 4], y = q[iq + 5], z = q[iq + 6];
  Eigen::Matrix<double, 4, 3> G;
  G << -x, -y, -z, w, -z, y, z, w, -x, -y, x, w;
  return G;
}

// Left-multiplication matrix of quaternion a = (w, x, y, z): a ⊗ b = L(a) b.
Eigen::Matrix4d QuatLeft(const Eigen::Vector4d& a) {
  Eigen::Matrix4d L;
  L << a[0], -a[1], -a[2], -a[3], a[1], a[0], -a[3], a[2], a[2], a[3], a[0], -a[1], a[3], -a[2],
      a[1], a[0];
  return L;
}

// Right-multiplication matrix of quaternion b: a ⊗ b = R(b) a.
Eigen::Matrix4d QuatRight(const Eigen::Vector4d& b) {
  Eigen::Matrix4d R;
  R << b[0], -b[1], -b[2], -b[3], b[1], b[0], b[3], -b[2], b[2], -b[3], b[0], b[1], b[3], b[2],
      -b[1], b[0];
  return R;
}

// δ(r) = exp(r/2) = [cos(θ/2); sin(θ/2) r/θ], θ = ‖r‖, and its Jacobian ∂δ/∂r (4×3).
void QuatExp(const Eigen::Vector3d& r, Eigen::Vector4d* delta, Eigen::Matrix<double, 4, 3>* D) {
  const double theta = r.norm();
  if (theta < 1e-8) {
    *delta << 1.0, 0.5 * r;
    D->row(0) = -0.25 * r.transpose();
    D->bottomRows<3>() = 0.5 * Eigen::Matrix3d::Identity();
    return;
  }
  const double s = std::sin(0.5 * theta), c = std::cos(0.5 * theta);
  const Eigen::Vector3d r_hat = r / theta;
  *delta << c, s * r_hat;
  D->row(0) = -0.5 * s * r_hat.transpose();
  D->bottomRows<3>() = (s / theta) * (Eigen::Matrix3d::Identity() - r_hat * r_hat.transpose()) +
                       0.5 * c * r_hat * r_hat.transpose();
}

}  // namespace

void Model::ObjectJacobians(const ObjectInfo& object, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                            ObjectJacobianBlocks* blocks) const {
  blocks->D_q.setIdentity();
  blocks->D_v.setZero();
  blocks->E.setZero();
  blocks->E_inv.setZero();
  blocks->D_v.topLeftCorner<3, 3>().diagonal().setConstant(dt);
  blocks->E.topLeftCorner<3, 3>().setIdentity();
  blocks->E_inv.topLeftCorner<3, 3>().setIdentity();
  if (object.kind == ObjectKind::kPlanar) return;
  // Positions move linearly; the quaternion by quat ⊗ δ(dt ω): D_q = R(δ), D_v = dt L(quat) ∂δ/∂r.
  const int iq = object.q_index, iv = object.v_index;
  Eigen::Vector4d delta;
  Eigen::Matrix<double, 4, 3> D_delta;
  QuatExp(dt * v.segment<3>(iv + 3), &delta, &D_delta);
  blocks->D_q.bottomRightCorner<4, 4>() = QuatRight(delta);
  blocks->D_v.bottomRightCorner<4, 3>() = dt * QuatLeft(q.segment<4>(iq + 3)) * D_delta;
  const Eigen::Matrix<double, 4, 3> G = QuatRate(q, iq);
  blocks->E.bottomRightCorner<4, 3>() = 0.5 * G;
  blocks->E_inv.bottomRightCorner<3, 4>() = 2.0 * G.transpose();
}

void Model::ConfigurationJacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  Eigen::Ref<Eigen::MatrixXd> E) const {
  SetZero(E);
  for (const ObjectInfo& object : objects_) {
    const int iq = object.q_index, iv = object.v_index;
    E.block<3, 3>(iq, iv).setIdentity();
    if (object.kind == ObjectKind::kFree) E.block<4, 3>(iq + 3, iv + 3) = 0.5 * QuatRate(q, iq);
  }
  const int nr = nq_r();
  E.bottomRightCorner(nr, nr).diagonal().setOnes();
}

void Model::IntegrateJacobians(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                               Eigen::Ref<Eigen::MatrixXd> D_q,
                               Eigen::Ref<Eigen::MatrixXd> D_v) const {
  SetZero(D_q);
  D_q.diagonal().setOnes();
  SetZero(D_v);
  ObjectJacobianBlocks blocks;
  for (const ObjectInfo& object : objects_) {
    ObjectJacobians(object, q, v, dt, &blocks);
    D_q.block(object.q_index, object.q_index, object.nq, object.nq) =
        blocks.D_q.topLeftCorner(object.nq, object.nq);
    D_v.block(object.q_index, object.v_index, object.nq, object.nv) =
        blocks.D_v.topLeftCorner(object.nq, object.nv);
  }
  const int nr = nq_r();
  D_v.bottomRightCorner(nr, nr).diagonal().setConstant(dt);
}

void Model::ConfigurationJacobianInverse(const Eigen::Ref<const Eigen::VectorXd>& q,
                                         Eigen::Ref<Eigen::MatrixXd> E_inv) const {
  SetZero(E_inv);
  for (const ObjectInfo& object : objects_) {
    const int iq = object.q_index, iv = object.v_index;
    E_inv.block<3, 3>(iv, iq).setIdentity();
    if (object.kind == ObjectKind::kFree) {
      E_inv.block<3, 4>(iv + 3, iq + 3) = 2.0 * QuatRate(q, iq).transpose();
    }
  }
  const int nr = nq_r();
  E_inv.bottomRightCorner(nr, nr).diagonal().setOnes();
}

void Model::CheckConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const std::string& field) const {
  if (q.size() != nq()) {
    throw InputError("", field,
                     "expected " + std::to_string(nq()) + " numbers (q_o then q_r), got " +
                         std::to_string(q.size()));
  }
  for (int i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i]))
      throw InputError("", field, "entry " + CoordinateName(i) + " is not finite");
  }
  for (const ObjectInfo& object : objects_) {
    if (object.kind == ObjectKind::kFree && q.segment<4>(object.q_index + 3).norm() < 1e-9) {
      throw InputError("", field, "quaternion of '" + object.body + "' is zero");
    }
  }
}

void Model::CheckCommand(const Eigen::Ref<const Eigen::VectorXd>& u,
                         const std::string& field) const {
  if (u.size() != nq_r()) {
    throw InputError("", field,
                     "expected " + std::to_string(nq_r()) + " robot joint commands, got " +
                         std::to_string(u.size()));
  }
  for (int i = 0; i < u.size(); ++i) {
    if (!std::isfinite(u[i]))
      throw InputError("", field, "command for '" + robot_[i].name + "' is not finite");
  }
}

void Model::ClampCommand(Eigen::Ref<Eigen::VectorXd> u) const {
  for (int i = 0; i < nq_r(); ++i) {
    if (robot_[i].limited) u[i] = std::min(std::max(u[i], robot_[i].lower), robot_[i].upper);
  }
}

std::string Model::CoordinateName(int i) const {
  static const char* kFree[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  static const char* kPlanar[] = {"x", "y", "theta"};
  for (const ObjectInfo& object : objects_) {
    if (i >= object.q_index && i < object.q_index + object.nq) {
      const int k = i - object.q_index;
      return object.body + "." + (object.kind == ObjectKind::kFree ? kFree[k] : kPlanar[k]);
    }
  }
  return robot_[i - nq_o_].name;
}

Data::Data(std::shared_ptr<const Model> model) : model_(std::move(model)) {
  d_ = mj_makeData(model_->mj());
  if (d_ == nullptr) throw std::runtime_error("MuJoCo could not allocate mjData");
  const std::vector<int>& dof = model_->v_to_dof();
  dof_to_v_.assign(static_cast<size_t>(model_->mj()->nv), model_->nv());
  for (int i = 0; i < model_->nv(); ++i) dof_to_v_[static_cast<size_t>(dof[i])] = i;
  SetConfiguration(model_->q_start());
}

Data::~Data() {
  if (d_ != nullptr) mj_deleteData(d_);
}

void Data::SetConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q) {
  const mjModel* m = model_->mj();
  model_->ToQpos(q, d_->qpos);
  mj_kinematics(m, d_);
  mj_comPos(m, d_);
  mj_crb(m, d_);
}

void Data::MassMatrix(Eigen::Ref<Eigen::MatrixXd> M) const {
  const mjModel* m = model_->mj();
  const std::vector<int>& dof = model_->v_to_dof();
  const int n = static_cast<int>(M.rows());
  M.setZero();
  // MuJoCo's sparse qM holds, from dof_Madr[i] on, M(i, i) and then M(i, j) for the ancestors
  // j = parent(i), parent(parent(i)), … of dof i; every other entry of M is zero.
  for (int a = 0; a < n; ++a) {
    int address = m->dof_Madr[dof[a]];
    for (int j = dof[a]; j >= 0; j = m->dof_parentid[j], ++address) {
      const int b = dof_to_v_[static_cast<size_t>(j)];
      if (b >= n) continue;
      M(a, b) = d_->qM[address];
      M(b, a) = d_->qM[address];
    }
  }
}

}  // namespace contactplan::model
