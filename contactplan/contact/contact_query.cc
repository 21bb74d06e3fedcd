#include "contactplan/contact/contact_query.h"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "contactplan/contact/tangent_basis.h"
#include "contactplan/io/error.h"

namespace contactplan::contact {
namespace {

// Owner codes: the environment, the robot, or an object index k ≥ 0. Ranks order the pair sides.
constexpr int kEnvironment = -2;
constexpr int kRobot = -1;

int Rank(int owner) { return owner == kEnvironment ? 0 : owner == kRobot ? 1 : 2 + owner; }

std::vector<int> BodyOwners(const model::Model& model) {
  const mjModel* m = model.mj();
  std::vector<bool> has_robot_joint(static_cast<size_t>(m->nbody), false);
  for (const model::RobotJointInfo& joint : model.robot_joints()) {
    has_robot_joint[static_cast<size_t>(m->jnt_bodyid[joint.joint_id])] = true;
  }
  std::vector<int> object_of(static_cast<size_t>(m->nbody), -1);
  for (size_t k = 0; k < model.objects().size(); ++k) {
    object_of[static_cast<size_t>(model.objects()[k].body_id)] = static_cast<int>(k);
  }
  // MuJoCo lists every body after its parent.
  std::vector<int> owner(static_cast<size_t>(m->nbody), kEnvironment);
  for (int b = 1; b < m->nbody; ++b) {
    if (object_of[b] >= 0) {
      owner[b] = object_of[b];
    } else if (has_robot_joint[b]) {
      owner[b] = kRobot;
    } else {
      owner[b] = owner[m->body_parentid[b]];
    }
  }
  return owner;
}

// The geom named `name` and every geom of the body named `name`.
std::set<int> ResolveGeoms(const mjModel* m, const std::string& name, const model::TaskSpec& task,
                           const std::string& field) {
  std::set<int> geoms;
  const int geom = mj_name2id(m, mjOBJ_GEOM, name.c_str());
  if (geom >= 0) geoms.insert(geom);
  const int body = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (body >= 0) {
    for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g) {
      geoms.insert(g);
    }
  }
  if (geom < 0 && body < 0) {
    throw task.FieldError(field, "a geom or body name of the model, got '" + name + "'");
  }
  return geoms;
}

std::pair<int, int> Sorted(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

bool NamesPair(const std::set<int>& first, const std::set<int>& second, int a, int b) {
  return (first.count(a) && second.count(b)) || (first.count(b) && second.count(a));
}

bool MujocoExcluded(const mjModel* m, int body1, int body2) {
  // MuJoCo 2.2 signature: (lower body id + 1) << 16 | (higher body id + 1).
  const auto [lo, hi] = Sorted(body1, body2);
  const int signature = ((lo + 1) << 16) + hi + 1;
  for (int i = 0; i < m->nexclude; ++i) {
    if (m->exclude_signature[i] == signature) return true;
  }
  return false;
}

double MujocoFriction(const mjModel* m, int g1, int g2) {
  const double mu1 = m->geom_friction[3 * g1], mu2 = m->geom_friction[3 * g2];
  if (m->geom_priority[g1] > m->geom_priority[g2]) return mu1;
  if (m->geom_priority[g2] > m->geom_priority[g1]) return mu2;
  return std::max(mu1, mu2);
}

}  // namespace

ContactQuery::ContactQuery(std::shared_ptr<const model::Model> model) : model_(std::move(model)) {
  const mjModel* m = model_->mj();
  const model::TaskSpec& task = model_->task();
  delta_ = task.contact.detection_distance;
  planar_ =
      !model_->objects().empty() &&
      std::all_of(model_->objects().begin(), model_->objects().end(),
                  [](const model::ObjectInfo& o) { return o.kind == model::ObjectKind::kPlanar; });

  std::vector<std::pair<std::set<int>, std::set<int>>> excludes;
  for (size_t k = 0; k < task.contact.exclude.size(); ++k) {
    const std::string field = "contact.exclude[" + std::to_string(k) + "]";
    const auto& [first, second] = task.contact.exclude[k];
    excludes.emplace_back(ResolveGeoms(m, first, task, field),
                          ResolveGeoms(m, second, task, field));
  }
  std::vector<std::pair<std::set<int>, std::set<int>>> overrides;
  for (size_t k = 0; k < task.contact.friction.size(); ++k) {
    const std::string field = "contact.friction[" + std::to_string(k) + "].pair";
    const model::FrictionOverride& entry = task.contact.friction[k];
    overrides.emplace_back(ResolveGeoms(m, entry.a, task, field),
                           ResolveGeoms(m, entry.b, task, field));
  }
  std::map<std::pair<int, int>, int> explicit_pairs;  // Sorted geom pair → MJCF <pair> index.
  for (int i = 0; i < m->npair; ++i) {
    explicit_pairs[Sorted(m->pair_geom1[i], m->pair_geom2[i])] = i;
  }

  const std::vector<int> owner = BodyOwners(*model_);
  for (int g1 = 0; g1 < m->ngeom; ++g1) {
    for (int g2 = g1 + 1; g2 < m->ngeom; ++g2) {
      const int body1 = m->geom_bodyid[g1], body2 = m->geom_bodyid[g2];
      if (body1 == body2) continue;
      const int owner1 = owner[body1], owner2 = owner[body2];
      if (owner1 == owner2) continue;  // Environment, robot or one object with itself.
      const bool robot_environment = (owner1 == kRobot && owner2 == kEnvironment) ||
                                     (owner1 == kEnvironment && owner2 == kRobot);
      if (robot_environment && !task.contact.robot_environment) continue;

      const auto pair_it = explicit_pairs.find({g1, g2});
      if (pair_it == explicit_pairs.end()) {
        const bool compatible = (m->geom_contype[g1] & m->geom_conaffinity[g2]) ||
                                (m->geom_contype[g2] & m->geom_conaffinity[g1]);
        if (!compatible || MujocoExcluded(m, body1, body2)) continue;
      }
      if (std::any_of(excludes.begin(), excludes.end(),
                      [&](const auto& e) { return NamesPair(e.first, e.second, g1, g2); })) {
        continue;
      }
      const int type1 = m->geom_type[g1], type2 = m->geom_type[g2];
      if (mjCOLLISIONFUNC[std::min(type1, type2)][std::max(type1, type2)] == nullptr) continue;

      CandidatePair pair;
      const bool first_is_a = Rank(owner1) < Rank(owner2);
      pair.geom_a = first_is_a ? g1 : g2;
      pair.geom_b = first_is_a ? g2 : g1;
      pair.body_a = m->geom_bodyid[pair.geom_a];
      pair.body_b = m->geom_bodyid[pair.geom_b];
      const int owner_a = owner[pair.body_a], owner_b = owner[pair.body_b];
      pair.object_a = owner_a >= 0 ? owner_a : -1;
      pair.object_b = owner_b >= 0 ? owner_b : -1;
      if (robot_environment) {
        pair.category = PairCategory::kRobotEnvironment;
      } else if (owner_a == kEnvironment) {
        pair.category = PairCategory::kObjectEnvironment;
      } else if (owner_a == kRobot) {
        pair.category = PairCategory::kObjectRobot;
      } else {
        pair.category = PairCategory::kObjectObject;
      }
      pair.mu = pair_it != explicit_pairs.end() ? m->pair_friction[5 * pair_it->second]
                                                : MujocoFriction(m, g1, g2);
      for (size_t k = 0; k < overrides.size(); ++k) {
        if (NamesPair(overrides[k].first, overrides[k].second, g1, g2)) {
          pair.mu = task.contact.friction[k].mu;
        }
      }
      pairs_.push_back(pair);
    }
  }
}

void ContactQuery::Compute(model::Data* data, ContactSet* out, bool with_jacobian) const {
  if (data->model().mj() != model_->mj()) {
    throw std::invalid_argument("ContactQuery::Compute: Data belongs to another Model");
  }
  const mjModel* m = model_->mj();
  mjData* d = data->mj();
  const std::vector<int>& v_to_dof = model_->v_to_dof();
  const int nv = model_->nv();
  const size_t jac_size = 3 * static_cast<size_t>(m->nv);
  if (out->narrow_phase_.size() != mjMAXCONPAIR) out->narrow_phase_.resize(mjMAXCONPAIR);
  if (out->jacp_a_.size() != jac_size) {
    out->jacp_a_.assign(jac_size, 0.0);
    out->jacp_b_.assign(jac_size, 0.0);
  }
  out->size_ = 0;
  out->has_jacobian_ = with_jacobian;

  for (const CandidatePair& pair : pairs_) {
    const int a = pair.geom_a, b = pair.geom_b;
    const double r_a = m->geom_rbound[a], r_b = m->geom_rbound[b];
    if (r_a > 0.0 && r_b > 0.0) {
      const Eigen::Map<const Eigen::Vector3d> p_WGa(d->geom_xpos + 3 * a),
          p_WGb(d->geom_xpos + 3 * b);
      if ((p_WGa - p_WGb).squaredNorm() >= (r_a + r_b + delta_) * (r_a + r_b + delta_)) continue;
    }
    const bool swap = m->geom_type[a] > m->geom_type[b];
    const int g1 = swap ? b : a, g2 = swap ? a : b;
    const int count = mjCOLLISIONFUNC[m->geom_type[g1]][m->geom_type[g2]](
        m, d, out->narrow_phase_.data(), g1, g2, delta_);

    for (int i = 0; i < count; ++i) {
      const mjContact& con = out->narrow_phase_[static_cast<size_t>(i)];
      if (!(con.dist < delta_)) continue;
      Contact& c = out->Append();
      c.geom_a = a;
      c.geom_b = b;
      c.body_a = pair.body_a;
      c.body_b = pair.body_b;
      c.object_a = pair.object_a;
      c.object_b = pair.object_b;
      c.category = pair.category;
      c.mu = pair.mu;
      c.phi = con.dist;
      c.n_W = Eigen::Map<const Eigen::Vector3d>(con.frame);
      if (swap) c.n_W = -c.n_W;
      const Eigen::Map<const Eigen::Vector3d> p_WM(con.pos);  // Midpoint of the witness points.
      c.p_WA = p_WM - 0.5 * c.phi * c.n_W;
      c.p_WB = p_WM + 0.5 * c.phi * c.n_W;
      if (planar_) {
        c.in_plane = PlanarTangentBasis(c.n_W, &c.t1_W, &c.t2_W);
      } else {
        c.in_plane = false;
        TangentBasis(c.n_W, &c.t1_W, &c.t2_W);
      }
      if (!with_jacobian) continue;

      c.J_c.resize(3, nv);
      const bool a_moves = pair.category != PairCategory::kObjectEnvironment &&
                           pair.category != PairCategory::kRobotEnvironment;
      // MuJoCo's Jacobians are 3 × m->nv, row-major.
      const double* jac_b = out->jacp_b_.data();
      const double* jac_a = out->jacp_a_.data();
      const int nv_mj = m->nv;
      mj_jac(m, d, out->jacp_b_.data(), nullptr, c.p_WB.data(), c.body_b);
      if (a_moves) {
        mj_jac(m, d, out->jacp_a_.data(), nullptr, c.p_WA.data(), c.body_a);
        for (int j = 0; j < nv; ++j) {
          const int dof = v_to_dof[static_cast<size_t>(j)];
          c.J_c.col(j) << jac_b[dof] - jac_a[dof], jac_b[nv_mj + dof] - jac_a[nv_mj + dof],
              jac_b[2 * nv_mj + dof] - jac_a[2 * nv_mj + dof];
        }
      } else {
        for (int j = 0; j < nv; ++j) {
          const int dof = v_to_dof[static_cast<size_t>(j)];
          c.J_c.col(j) << jac_b[dof], jac_b[nv_mj + dof], jac_b[2 * nv_mj + dof];
        }
      }
    }
  }
}

}  // namespace contactplan::contact
