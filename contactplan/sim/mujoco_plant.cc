#include "contactplan/sim/mujoco_plant.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"

namespace contactplan::sim {

using io::Clock;
using io::SecondsSince;

void CheckSettleTime(double seconds, const std::string& field) {
  if (!(seconds >= 0.0 && seconds <= kMaxSettleTimeS)) {
    throw io::InputError("", field, "a time in [0, " + std::to_string(kMaxSettleTimeS) + "] s");
  }
}

const char* ToString(PlantStatus status) {
  switch (status) {
    case PlantStatus::kOk:
      return "ok";
    case PlantStatus::kDiverged:
      return "diverged";
    case PlantStatus::kTimeLimit:
      return "time_limit";
  }
  return "unknown";
}

MujocoPlant::MujocoPlant(std::shared_ptr<const model::Model> model, const PlantOptions& options)
    : model_(std::move(model)), options_(options) {
  m_ = mj_copyModel(nullptr, model_->mj());
  if (m_ == nullptr) throw std::runtime_error("MuJoCo could not copy the model");
  if (options_.timestep > 0.0) m_->opt.timestep = options_.timestep;
  for (int i = 0; i < 3; ++i) m_->opt.gravity[i] = model_->gravity()[i];
  const auto& joints = model_->robot_joints();
  for (size_t k = 0; k < joints.size(); ++k) {
    int found = -1;
    for (int a = 0; a < m_->nu; ++a) {
      const bool on_joint =
          m_->actuator_trntype[a] == mjTRN_JOINT && m_->actuator_trnid[2 * a] == joints[k].joint_id;
      // A position servo: force = kp·ctrl − kp·q (− kv·q̇): gain fixed, bias affine in q.
      const bool position = m_->actuator_gaintype[a] == mjGAIN_FIXED &&
                            m_->actuator_biastype[a] == mjBIAS_AFFINE &&
                            m_->actuator_biasprm[a * mjNBIAS + 1] < 0.0;
      if (on_joint && position) found = a;
    }
    if (found < 0) {
      mj_deleteModel(m_);
      m_ = nullptr;
      throw io::InputError(
          model_->task().file, "robot.joints[" + std::to_string(k) + "]",
          "joint '" + joints[k].name + "' has no <position> actuator in the model");
    }
    m_->actuator_gainprm[found * mjNGAIN] = joints[k].stiffness;
    m_->actuator_biasprm[found * mjNBIAS + 1] = -joints[k].stiffness;
    m_->actuator_ctrllimited[found] = 0;
    m_->actuator_forcelimited[found] = 0;
    actuator_.push_back(found);
  }
  d_ = mj_makeData(m_);
  substeps_ = std::max(1, static_cast<int>(std::lround(model_->task().sim.h / m_->opt.timestep)));
}

MujocoPlant::~MujocoPlant() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

void MujocoPlant::Reset(const Eigen::VectorXd& q0) {
  model_->CheckConfiguration(q0, "q0");
  mj_resetData(m_, d_);
  Eigen::VectorXd q = q0;
  model_->NormalizeQuaternions(q);
  model_->ToQpos(q, d_->qpos);
  mj_forward(m_, d_);
  u_prev_ = q.tail(model_->nq_r());
  mujoco_steps_ = 0;
}

bool MujocoPlant::StepTo(const Eigen::VectorXd& u_next, int substeps, bool ramp) {
  const int nr = model_->nq_r();
  for (int s = 1; s <= substeps; ++s) {
    const double alpha = ramp ? static_cast<double>(s) / substeps : 1.0;
    for (int i = 0; i < nr; ++i)
      d_->ctrl[actuator_[i]] = (1 - alpha) * u_prev_[i] + alpha * u_next[i];
    // Gravity (and Coriolis) compensation of the robot joints, as the CQDC model assumes.
    mj_step1(m_, d_);
    for (const model::RobotJointInfo& joint : model_->robot_joints()) {
      const int dof = m_->jnt_dofadr[joint.joint_id];
      d_->qfrc_applied[dof] = d_->qfrc_bias[dof];
    }
    mj_step2(m_, d_);
    ++mujoco_steps_;
  }
  u_prev_ = u_next;
  for (int i = 0; i < m_->nq; ++i) {
    if (!std::isfinite(d_->qpos[i])) return false;
  }
  return true;
}

PlantStatus MujocoPlant::Advance(const Eigen::VectorXd& u, Eigen::VectorXd* q) {
  model_->CheckCommand(u, "u");
  if (!StepTo(u, substeps_, true)) return PlantStatus::kDiverged;
  q->resize(model_->nq());
  model_->FromQpos(d_->qpos, *q);
  return PlantStatus::kOk;
}

int MujocoPlant::HoldSteps(double seconds) const {
  const double steps = std::round(seconds / m_->opt.timestep);
  // Also rejects NaN (every comparison is false).
  if (!(seconds >= 0.0 && std::isfinite(seconds) &&
        steps <= static_cast<double>(std::numeric_limits<int>::max()))) {
    throw io::InputError("", "settle_time",
                         "a finite time >= 0 of at most " +
                             std::to_string(std::numeric_limits<int>::max()) + " MuJoCo steps");
  }
  return static_cast<int>(steps);
}

PlantStatus MujocoPlant::HoldFor(int steps, Clock::time_point start, Eigen::VectorXd* q) {
  for (int done = 0; done < steps;) {
    const int chunk = std::min(substeps_, steps - done);
    if (!StepTo(u_prev_, chunk, false)) return PlantStatus::kDiverged;
    done += chunk;
    if (SecondsSince(start) > options_.max_wall_time_s) return PlantStatus::kTimeLimit;
  }
  q->resize(model_->nq());
  model_->FromQpos(d_->qpos, *q);
  return PlantStatus::kOk;
}

PlantStatus MujocoPlant::Hold(double seconds, Eigen::VectorXd* q) {
  const int steps = HoldSteps(seconds);
  return HoldFor(steps, Clock::now(), q);
}

PlantResult MujocoPlant::Execute(const Eigen::VectorXd& q0, const std::vector<Eigen::VectorXd>& u) {
  model_->CheckConfiguration(q0, "q0");
  for (size_t k = 0; k < u.size(); ++k) model_->CheckCommand(u[k], "u[" + std::to_string(k) + "]");
  const int settle_steps = HoldSteps(options_.settle_time);
  const Clock::time_point start = Clock::now();
  PlantResult result;
  Reset(q0);
  Eigen::VectorXd q(model_->nq());
  model_->FromQpos(d_->qpos, q);
  result.q.push_back(q);
  for (size_t k = 0; k < u.size(); ++k) {
    if (Advance(u[k], &q) != PlantStatus::kOk) {
      result.status = PlantStatus::kDiverged;
      break;
    }
    result.q.push_back(q);
    if (SecondsSince(start) > options_.max_wall_time_s) {
      result.status = PlantStatus::kTimeLimit;
      break;
    }
  }
  if (result.status == PlantStatus::kOk && options_.settle_time > 0) {
    result.status = HoldFor(settle_steps, start, &q);
    if (result.status == PlantStatus::kOk) result.q.push_back(q);
  }
  result.mujoco_steps = mujoco_steps_;
  result.wall_time_s = SecondsSince(start);
  return result;
}

}  // namespace contactplan::sim
