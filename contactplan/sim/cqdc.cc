#include "contactplan/sim/cqdc.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "contactplan/io/error.h"

namespace contactplan::sim {

namespace {

// Object o's rows of B and A (CqdcSimulator::AssembleDerivatives) in the object's fixed block
// sizes (NQ × NV: 7 × 6 free, 3 × 3 planar), from ∂v/∂(u, δ) in `dv` (zero object rows without
// `with_dv`, i.e. frozen objects; dv's columns: u, then δ):
//   B_o = D_v,oo ∂v_o/∂u,   X_o = D_v,oo ∂v_o/∂δ,
// X_o's robot columns into A (E⁺ = I there), its object columns into X_obj; then X_obj's v_o
// columns += D_q,oo E_oo.
template <int NQ, int NV>
void ObjectRows(const model::ObjectInfo& object, const model::ObjectJacobianBlocks& blocks,
                const Eigen::MatrixXd& dv, bool with_dv, int nq_o, Eigen::MatrixXd* B,
                Eigen::MatrixXd* A, Eigen::MatrixXd* X_obj) {
  const int iq = object.q_index, iv = object.v_index;
  const int nr = static_cast<int>(B->cols()), nv_o = static_cast<int>(X_obj->cols());
  if (with_dv) {
    const Eigen::Matrix<double, NQ, NV> D_v_oo = blocks.D_v.topLeftCorner<NQ, NV>();
    // Coefficient-based products (lazyProduct): NV terms per entry, no general matrix product.
    const auto dv_o = dv.middleRows<NV>(iv);
    B->middleRows<NQ>(iq).noalias() = D_v_oo.lazyProduct(dv_o.leftCols(nr));
    X_obj->middleRows<NQ>(iq).noalias() = D_v_oo.lazyProduct(dv_o.middleCols(nr, nv_o));
    A->block(iq, nq_o, NQ, nr).noalias() = D_v_oo.lazyProduct(dv_o.rightCols(nr));
  } else {
    B->middleRows<NQ>(iq).setZero();
    X_obj->middleRows<NQ>(iq).setZero();
    A->block(iq, nq_o, NQ, nr).setZero();
  }
  X_obj->block<NQ, NV>(iq, iv).noalias() +=
      blocks.D_q.topLeftCorner<NQ, NQ>().lazyProduct(blocks.E.topLeftCorner<NQ, NV>());
}

// Object o's columns of A = X E⁺: A_o = Σ_t X_{v_o + t} E⁺(v_o + t, q_o …), NV columns of X each.
template <int NQ, int NV>
void ObjectColumns(const model::ObjectInfo& object, const model::ObjectJacobianBlocks& blocks,
                   const Eigen::MatrixXd& X_obj, Eigen::MatrixXd* A) {
  const int iq = object.q_index, iv = object.v_index;
  for (int c = 0; c < NQ; ++c) {
    auto A_c = A->col(iq + c);
    A_c = blocks.E_inv(0, c) * X_obj.col(iv);
    for (int t = 1; t < NV; ++t) A_c += blocks.E_inv(t, c) * X_obj.col(iv + t);
  }
}

}  // namespace

void CqdcSimulator::set_kappa(double kappa) {
  if (!(kappa > 0.0) || !std::isfinite(kappa)) {
    throw io::InputError("", "kappa", "a finite barrier weight > 0");
  }
  options_.barrier.kappa = kappa;
}

const char* ToString(StepStatus status) {
  switch (status) {
    case StepStatus::kSolved:
      return "solved";
    case StepStatus::kMaxIterations:
      return "max_iterations";
    case StepStatus::kInfeasible:
      return "infeasible";
    case StepStatus::kNumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

CqdcOptions CqdcOptions::FromTask(const model::TaskSpec& task) {
  CqdcOptions options;
  options.mode = task.sim.mode;
  options.mass_scale = task.sim.mass_scale;
  const ConeModel cone =
      task.sim.cone == model::ConeModel::kPyramid ? ConeModel::kPyramid : ConeModel::kIcecream;
  options.barrier.cone = cone;
  options.barrier.kappa = task.sim.kappa;
  options.exact.cone = cone;
  return options;
}

CqdcSimulator::CqdcSimulator(std::shared_ptr<const model::Model> model, const CqdcOptions& options)
    : CqdcSimulator(model, std::make_shared<const contact::ContactQuery>(model), options) {}

CqdcSimulator::CqdcSimulator(std::shared_ptr<const model::Model> model,
                             std::shared_ptr<const contact::ContactQuery> query,
                             const CqdcOptions& options)
    : model_(std::move(model)), query_(std::move(query)), options_(options), data_(model_) {
  if (!(options_.mass_scale >= 0.0) || !std::isfinite(options_.mass_scale)) {
    throw io::InputError(model_->task().file, "sim.mass_scale", "expected a finite number >= 0");
  }
  if (!(options_.barrier.kappa > 0.0) || !std::isfinite(options_.barrier.kappa)) {
    throw io::InputError(model_->task().file, "sim.kappa", "expected a finite number > 0");
  }
  frozen_objects_ = options_.mass_scale == 0.0;
  options_.exact.warm_start = options_.warm_start;
  // Each StepProblem is built from the checked q and u (Step) and the model: the barrier step's
  // O(size) entry scans would repeat those checks (a non-finite entry still ends in a failure
  // status, BarrierOptions::check_entries).
  options_.barrier.check_entries = false;
  const int nv = model_->nv(), nq = model_->nq(), nr = model_->nq_r();
  num_decision_ = frozen_objects_ ? nr : nv;
  M_.resize(nv, nv);
  object_jacobians_.resize(model_->objects().size());
  X_obj_.resize(nq, model_->nv_o());
  problem_.h = model_->task().sim.h;
  // ∂τ/∂(u, δ) (ComputeDerivatives) is zero outside the entries that each step overwrites.
  tangent_.dtau.setZero(num_decision_, nr + nv);
  tangent_t_.dtau_t.setZero(nr + nv, num_decision_);
  jacp_.resize(3 * static_cast<size_t>(model_->mj()->nv));
  problem_.tangent_dim = query_->planar() ? 1 : 2;
}

void CqdcSimulator::FillContactRows(const contact::ContactSet& contacts,
                                    const std::vector<int>& indices,
                                    const contact::ContactSet* reference,
                                    Eigen::Ref<Eigen::MatrixXd> Jc) const {
  const int rows = problem_.rows_per_contact();
  const int offset = frozen_objects_ ? model_->nv_o() : 0;
  for (size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] < 0) {
      Jc.middleRows(rows * k, rows).setZero();
      continue;
    }
    const contact::Contact& c = contacts[indices[k]];
    Eigen::Vector3d t1 = c.t1_W;
    if (reference != nullptr) {
      const Eigen::Vector3d& t1_reference = (*reference)[used_contacts_[k]].t1_W;
      t1 = (t1_reference - t1_reference.dot(c.n_W) * c.n_W).normalized();
    }
    // Column by column, [nᵀ; t1ᵀ; t2ᵀ] times the 3-vector J_c e_j (a fixed-size product).
    Eigen::Matrix3d frame;
    frame.row(0) = c.n_W.transpose();
    frame.row(1) = t1.transpose();
    frame.row(2) = c.n_W.cross(t1).transpose();
    for (int j = 0; j < num_decision_; ++j) {
      const Eigen::Vector3d rows_j = frame * c.J_c.col(offset + j);
      Jc(rows * k, j) = rows_j(0);
      Jc(rows * k + 1, j) = rows_j(1);
      if (rows == 3) Jc(rows * k + 2, j) = rows_j(2);
    }
  }
}

void CqdcSimulator::BuildProblem(const Eigen::Ref<const Eigen::VectorXd>& q) {
  const mjModel* m = model_->mj();
  const int nv_o = model_->nv_o(), nr = model_->nq_r();
  const double h = problem_.h;
  data_.SetConfiguration(q);
  if (!frozen_objects_) data_.MassMatrix(M_.topLeftCorner(nv_o, nv_o));

  problem_.Q.setZero(num_decision_, num_decision_);
  problem_.tau.resize(num_decision_);
  const Eigen::VectorXd& K = model_->K_r();
  problem_.Q.bottomRightCorner(nr, nr).diagonal() = h * h * K;
  problem_.tau.tail(nr) = h * K.cwiseProduct(result_.u - q.tail(nr));
  if (!frozen_objects_ && nv_o > 0) {
    const double max_mass = M_.topLeftCorner(nv_o, nv_o).diagonal().maxCoeff();
    const double epsilon = h * h * K.minCoeff() / (options_.mass_scale * max_mass);
    problem_.Q.topLeftCorner(nv_o, nv_o) = epsilon * M_.topLeftCorner(nv_o, nv_o);
    // τ_g,o = Σ_objects m_subtree J_com(subtree)ᵀ g, restricted to the object's velocities.
    problem_.tau.head(nv_o).setZero();
    std::vector<mjtNum>& jacp = jacp_;
    for (const model::ObjectInfo& object : model_->objects()) {
      mj_jacSubtreeCom(m, const_cast<mjData*>(data_.mj()), jacp.data(), object.body_id);
      for (int j = 0; j < object.nv; ++j) {
        const int dof = model_->v_to_dof()[object.v_index + j];
        double force = 0.0;
        for (int a = 0; a < 3; ++a) force += jacp[a * m->nv + dof] * model_->gravity()[a];
        problem_.tau[object.v_index + j] = h * object.mass * force;
      }
    }
  }

  query_->Compute(&data_, &contacts_, true);
  used_contacts_.clear();
  for (int i = 0; i < contacts_.size(); ++i) {
    if (problem_.tangent_dim == 1 && !contacts_[i].in_plane) continue;
    // With frozen objects the decision variables are the robot's velocities: a contact without a
    // robot side has Jc_i = 0 over them, so its constraint e_i ∈ K_i does not involve v (at
    // φ_i = 0 no v satisfies it strictly, at φ_i < 0 none at all): it is left out.
    const contact::PairCategory category = contacts_[i].category;
    if (frozen_objects_ && (category == contact::PairCategory::kObjectEnvironment ||
                            category == contact::PairCategory::kObjectObject)) {
      continue;
    }
    used_contacts_.push_back(i);
  }
  const int nc = static_cast<int>(used_contacts_.size());
  problem_.Jc.resize(nc * problem_.rows_per_contact(), num_decision_);
  problem_.phi.resize(nc);
  problem_.mu.resize(nc);
  for (int k = 0; k < nc; ++k) {
    problem_.phi[k] = contacts_[used_contacts_[k]].phi;
    problem_.mu[k] = contacts_[used_contacts_[k]].mu;
  }
  FillContactRows(contacts_, used_contacts_, nullptr, problem_.Jc);
}

bool CqdcSimulator::Solve() {
  if (options_.mode == model::StepMode::kSmoothed) {
    const bool warm = options_.warm_start && has_warm_start_;
    SolveBarrierStep(problem_, options_.barrier, &barrier_workspace_, &barrier_result_,
                     warm ? &warm_start_v_ : nullptr);
    has_warm_start_ = barrier_result_.status == BarrierStatus::kConverged;
    if (has_warm_start_) warm_start_v_ = barrier_result_.v;
    result_.solver_status = ToString(barrier_result_.status);
    result_.iterations = barrier_result_.newton_iterations + barrier_result_.phase1_iterations;
    switch (barrier_result_.status) {
      case BarrierStatus::kConverged:
        result_.status = StepStatus::kSolved;
        break;
      case BarrierStatus::kMaxIterations:
      case BarrierStatus::kLineSearchFailed:
        result_.status = StepStatus::kMaxIterations;
        break;
      case BarrierStatus::kInfeasibleStart:
        result_.status = StepStatus::kInfeasible;
        break;
      case BarrierStatus::kNumericalFailure:
        result_.status = StepStatus::kNumericalFailure;
        break;
    }
    if (result_.status == StepStatus::kSolved || result_.status == StepStatus::kMaxIterations) {
      result_.v.head(num_decision_) = barrier_result_.v;
      result_.lambda = barrier_result_.lambda;
    }
    return result_.status == StepStatus::kSolved;
  }
  const ExactStepResult& exact = exact_solver_.Solve(problem_, options_.exact);
  result_.solver_status = opt::ToString(exact.status);
  result_.iterations = exact.iterations;
  switch (exact.status) {
    case opt::SolveStatus::kSolved:
      result_.status = StepStatus::kSolved;
      break;
    case opt::SolveStatus::kMaxIterations:
    case opt::SolveStatus::kTimeLimit:
      result_.status = StepStatus::kMaxIterations;
      break;
    case opt::SolveStatus::kPrimalInfeasible:
      result_.status = StepStatus::kInfeasible;
      break;
    default:
      result_.status = StepStatus::kNumericalFailure;
      break;
  }
  if (result_.status == StepStatus::kSolved || result_.status == StepStatus::kMaxIterations) {
    result_.v.head(num_decision_) = exact.v;
    result_.lambda = exact.lambda;
  }
  return result_.status == StepStatus::kSolved;
}

bool CqdcSimulator::Differentiate(const StepProblemTangent& tangent, StepDerivatives* derivatives) {
  if (options_.mode == model::StepMode::kSmoothed) {
    // ∂λ/∂u only: the tangent's first n_r columns.
    return ComputeBarrierStepDerivatives(problem_, tangent, &barrier_workspace_, derivatives,
                                         model_->nq_r());
  }
  return exact_solver_.Differentiate(problem_, tangent, derivatives);
}

const StepResult& CqdcSimulator::Step(const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& u,
                                      bool with_derivatives) {
  model_->CheckConfiguration(q, "q");
  model_->CheckCommand(u, "u");
  // q and u may alias this simulator's result (Step(previous.q_next, previous.u)), which the step
  // overwrites: everything below reads the copies.
  q_ = q;
  u_ = u;
  const int nv = model_->nv(), nr = model_->nq_r();
  result_.u = u_;
  model_->ClampCommand(result_.u);
  clamped_.resize(nr);
  for (int i = 0; i < nr; ++i) clamped_[i] = result_.u[i] != u_[i];
  result_.tangent_dim = problem_.tangent_dim;
  result_.has_derivatives = false;
  result_.v.setZero(nv);
  result_.q_next = q_;
  result_.iterations = 0;

  BuildProblem(q_);
  result_.lambda.resize(problem_.num_contacts() * problem_.rows_per_contact());
  result_.lambda.setConstant(std::numeric_limits<double>::quiet_NaN());
  const bool solved = Solve();
  if (frozen_objects_) {  // v = [0; v_r]: the solver's robot velocities move to the tail.
    for (int i = nr - 1; i >= 0; --i) result_.v[nv - nr + i] = result_.v[i];
    result_.v.head(nv - nr).setZero();
  }
  if (result_.status == StepStatus::kSolved || result_.status == StepStatus::kMaxIterations) {
    model_->Integrate(q_, result_.v, problem_.h, result_.q_next);
  }
  if (!with_derivatives || !solved) return result_;

  ComputeDerivatives(q_);
  return result_;
}

void CqdcSimulator::ComputeDerivatives(const Eigen::Ref<const Eigen::VectorXd>& q) {
  const int nq = model_->nq(), nv = model_->nv(), nr = model_->nq_r();
  const int nc = problem_.num_contacts();
  const double h = problem_.h;
  const Eigen::VectorXd& K = model_->K_r();
  const int r0 = num_decision_ - nr;

  // One tangent for B and A: columns 0 … n_r − 1 are u, with ∂τ/∂u = [0; h K_r] (zero for a
  // command clamped at its limit); columns n_r … n_r + n_v − 1 are δ (q ⊕ δ), with ∂τ/∂δ = −h K_r
  // on the robot block and ∂φ/∂δ = nᵀ J_c.
  const int k_total = nr + nv;
  if (options_.mode == model::StepMode::kSmoothed && !options_.include_dJ_dq) {
    // The same tangent transposed (row c: (∂τ/∂p_c)ᵀ, (∂φ/∂p_c)ᵀ) and without ∂Jc/∂δ, which the
    // barrier step's derivatives take as it is.
    for (int i = 0; i < nr; ++i) {
      tangent_t_.dtau_t(i, r0 + i) = clamped_[i] ? 0.0 : h * K[i];
      tangent_t_.dtau_t(nv + i, r0 + i) = -h * K[i];
    }
    tangent_t_.dphi_t.resize(k_total, nc);
    for (int k = 0; k < nc; ++k) {
      const contact::Contact& c = contacts_[used_contacts_[k]];
      tangent_t_.dphi_t.col(k).head(nr).setZero();
      for (int j = 0; j < nv; ++j) tangent_t_.dphi_t(nr + j, k) = c.n_W.dot(c.J_c.col(j));
    }
    if (!ComputeBarrierStepDerivatives(problem_, tangent_t_, &barrier_workspace_, &derivatives_,
                                       nr)) {
      return;
    }
    AssembleDerivatives(q);
    return;
  }
  for (int i = 0; i < nr; ++i) {
    tangent_.dtau(r0 + i, i) = clamped_[i] ? 0.0 : h * K[i];
    tangent_.dtau(r0 + i, nv + i) = -h * K[i];  // Column n_r + (n_v − n_r + i): δ of joint i.
  }
  tangent_.dphi.resize(nc, k_total);
  tangent_.dphi.leftCols(nr).setZero();
  for (int k = 0; k < nc; ++k) {
    const contact::Contact& c = contacts_[used_contacts_[k]];
    for (int j = 0; j < nv; ++j) tangent_.dphi(k, nr + j) = c.n_W.dot(c.J_c.col(j));
  }
  tangent_.dJc.clear();
  if (options_.include_dJ_dq) {
    // ∂Jc/∂δ_j by central differences of the contact rows. Each contact is matched in the
    // perturbed set by its geom pair and nearest witness point (narrow phases may reorder points).
    // A contact that the query finds on one side only (on the other it is beyond the detection
    // distance) takes the one-sided difference against its rows at q; one found on neither side
    // gets ∂Jc_i/∂δ_j = 0.
    const int rows = problem_.rows_per_contact();
    tangent_.dJc.assign(k_total, Eigen::MatrixXd::Zero(problem_.Jc.rows(), num_decision_));
    Eigen::MatrixXd J_plus(problem_.Jc.rows(), num_decision_);
    Eigen::MatrixXd J_minus(problem_.Jc.rows(), num_decision_);
    Eigen::VectorXd q_moved(nq), direction(nv);
    const double step = options_.dJ_dq_step;
    std::vector<int> matched_plus(used_contacts_.size()), matched_minus(used_contacts_.size());
    for (int j = 0; j < nv; ++j) {
      direction.setZero();
      direction[j] = 1.0;
      for (int sign : {1, -1}) {
        std::vector<int>& matched = sign > 0 ? matched_plus : matched_minus;
        model_->Integrate(q, direction, sign * step, q_moved);
        data_.SetConfiguration(q_moved);
        query_->Compute(&data_, &perturbed_contacts_, true);
        for (size_t k = 0; k < used_contacts_.size(); ++k) {
          const contact::Contact& c = contacts_[used_contacts_[k]];
          matched[k] = -1;
          double best = 100.0 * step;  // Farther than any smooth motion of a witness point.
          for (int i = 0; i < perturbed_contacts_.size(); ++i) {
            const contact::Contact& p = perturbed_contacts_[i];
            if (p.geom_a != c.geom_a || p.geom_b != c.geom_b) continue;
            const double distance = (p.p_WB - c.p_WB).norm();
            if (distance < best) {
              best = distance;
              matched[k] = i;
            }
          }
        }
        // Rows in the reference tangent frame carried to the perturbed normal (the narrow phase's
        // own basis may switch branches between q and q ± step).
        FillContactRows(perturbed_contacts_, matched, &contacts_, sign > 0 ? J_plus : J_minus);
      }
      Eigen::MatrixXd& dJc = tangent_.dJc[static_cast<size_t>(nr + j)];
      for (size_t k = 0; k < used_contacts_.size(); ++k) {
        const bool plus = matched_plus[k] >= 0, minus = matched_minus[k] >= 0;
        const Eigen::Index first = rows * static_cast<Eigen::Index>(k);
        auto dJc_k = dJc.middleRows(first, rows);
        if (plus && minus) {
          dJc_k = (J_plus.middleRows(first, rows) - J_minus.middleRows(first, rows)) / (2 * step);
        } else if (plus) {
          dJc_k = (J_plus.middleRows(first, rows) - problem_.Jc.middleRows(first, rows)) / step;
        } else if (minus) {
          dJc_k = (problem_.Jc.middleRows(first, rows) - J_minus.middleRows(first, rows)) / step;
        }
      }
    }
    data_.SetConfiguration(q);
  }
  if (!Differentiate(tangent_, &derivatives_)) return;
  AssembleDerivatives(q);
}

void CqdcSimulator::AssembleDerivatives(const Eigen::Ref<const Eigen::VectorXd>& q) {
  const int nq = model_->nq(), nq_o = model_->nq_o(), nv_o = model_->nv_o(), nr = model_->nq_r();
  const double h = problem_.h;
  // D_q, D_v, E and E⁺ are block diagonal: one block per object (Model::ObjectJacobians) and, on
  // the robot, D_q = E = E⁺ = I and D_v = h I. With ∂v/∂(u, δ) (zero object rows when the objects
  // are frozen), per row block
  //   B = D_v ∂v/∂u,   X = D_q E + D_v ∂v/∂δ   (n_q × n_v),
  // and A = X E⁺ per column block: the robot columns are X's, and the columns of object o are X's
  // v_o columns (X_obj_) times E⁺_oo.
  const Eigen::MatrixXd& dv = derivatives_.dv;
  result_.B.resize(nq, nr);
  result_.A.resize(nq, nq);
  result_.B.bottomRows(nr) = h * dv.bottomLeftCorner(nr, nr);
  X_obj_.bottomRows(nr) = h * dv.bottomRows(nr).middleCols(nr, nv_o);
  result_.A.bottomRightCorner(nr, nr) = h * dv.bottomRightCorner(nr, nr);
  result_.A.bottomRightCorner(nr, nr).diagonal().array() += 1.0;
  const bool with_dv = !frozen_objects_;
  const std::vector<model::ObjectInfo>& objects = model_->objects();
  for (size_t o = 0; o < objects.size(); ++o) {
    model_->ObjectJacobians(objects[o], q, result_.v, h, &object_jacobians_[o]);
    if (objects[o].kind == model::ObjectKind::kFree) {
      ObjectRows<7, 6>(objects[o], object_jacobians_[o], dv, with_dv, nq_o, &result_.B, &result_.A,
                       &X_obj_);
    } else {
      ObjectRows<3, 3>(objects[o], object_jacobians_[o], dv, with_dv, nq_o, &result_.B, &result_.A,
                       &X_obj_);
    }
  }
  for (size_t o = 0; o < objects.size(); ++o) {
    if (objects[o].kind == model::ObjectKind::kFree) {
      ObjectColumns<7, 6>(objects[o], object_jacobians_[o], X_obj_, &result_.A);
    } else {
      ObjectColumns<3, 3>(objects[o], object_jacobians_[o], X_obj_, &result_.A);
    }
  }
  result_.dlambda_du = derivatives_.dlambda.leftCols(nr);
  result_.has_derivatives = true;
}

}  // namespace contactplan::sim
