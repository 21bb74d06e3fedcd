// contactplan/contact/contact_query.h
//
// Contact candidates closer than the task's detection distance δ (contact.detection_distance), with
// signed distance, witness points, normal, tangent basis, friction and contact Jacobian
// (conventions in contact/contact_set.h).
//
// Ownership. Every body belongs to exactly one owner: the nearest of itself and its ancestors that
// is an object body (owner: that object) or carries a robot joint (owner: the robot); bodies with
// neither, world body 0 included, are the environment. A geom belongs to its body's owner.
//
// Candidate pairs (fixed when the ContactQuery is built). A geom pair (a, b) is a candidate iff
//   - its owners form one of the pairs the contact model needs: object–environment, object–robot,
//     object–object (two different objects), and robot–environment when contact.robot_environment;
//     never robot–robot, environment–environment or two geoms of the same object;
//   - the geoms collide in MuJoCo's sense: contype/conaffinity compatible and their bodies not
//     in an MJCF <exclude>, or the pair is listed in an MJCF <contact><pair> (which bypasses both
//     filters, as in MuJoCo);
//   - neither the geoms nor their bodies are named together in the task's contact.exclude (a name
//     stands for the geom of that name and for every geom of the body of that name);
//   - MuJoCo has a narrow-phase function for the two geom types (it has none for plane–plane,
//     plane–hfield, hfield–hfield).
// MuJoCo's parent–child filter is not applied: objects and the environment do not move together.
//
// Friction of a pair: the last contact.friction entry that names it, else an MJCF <pair>'s first
// friction coefficient, else MuJoCo's rule on geom_friction[0]: the higher geom_priority wins,
// equal priorities take the maximum.
//
// Compute, at the configuration last given to Data::SetConfiguration:
//   1. broad phase per candidate pair:  ‖p_WGa − p_WGb‖ < r_a + r_b + δ  with r = geom_rbound,
//      skipped when either geom is a plane (rbound 0, unbounded);
//   2. narrow phase: mjCOLLISIONFUNC[type1][type2](m, d, con, g1, g2, δ) with type1 ≤ type2 (geoms
//      swapped, and the normal flipped back, when A's type is larger), up to mjMAXCONPAIR contacts
//      with dist < δ; MuJoCo reports the normal from g1 to g2 and the midpoint p of the two witness
//      points, so p_WA = p − φ/2 n_W, p_WB = p + φ/2 n_W;
//   3. tangent basis: PlanarTangentBasis when every object of the task is planar, else TangentBasis
//      (contact/tangent_basis.h);
//   4. J_c = J_B(p_WB) − J_A(p_WA), J_X(p) = mj_jac translational Jacobian of point p fixed to X's
//      body, columns mapped by Model::v_to_dof() (environment bodies have J = 0).
// MuJoCo's own collision settings (geom margins, mjData's contact list) are not touched.
#pragma once

#include <memory>
#include <vector>

#include "contactplan/contact/contact_set.h"
#include "contactplan/model/model.h"

namespace contactplan::contact {

// One candidate geom pair, ordered as in contact/contact_set.h (A the lower-ranked owner).
struct CandidatePair {
  int geom_a = -1, geom_b = -1;
  int body_a = -1, body_b = -1;
  int object_a = -1, object_b = -1;
  PairCategory category = PairCategory::kObjectEnvironment;
  double mu = 0.0;
};

class ContactQuery {
 public:
  // Resolves the task's contact.exclude and contact.friction names and builds the candidate pairs.
  // Throws io::InputError(task file, "contact.exclude[k]" or "contact.friction[k].pair", …) for a
  // name that is neither a geom nor a body of the model.
  explicit ContactQuery(std::shared_ptr<const model::Model> model);

  // Fills `out` with the candidates (φ < δ) at data's current configuration, J_c too when
  // `with_jacobian`. Thread-safe for distinct (data, out); allocation-free once `out` has held as
  // many contacts before.
  void Compute(model::Data* data, ContactSet* out, bool with_jacobian = true) const;

  const model::Model& model() const { return *model_; }
  const std::shared_ptr<const model::Model>& model_ptr() const { return model_; }
  double detection_distance() const { return delta_; }
  // Whether every object is planar (contacts carry the planar tangent basis).
  bool planar() const { return planar_; }
  const std::vector<CandidatePair>& candidate_pairs() const { return pairs_; }

 private:
  std::shared_ptr<const model::Model> model_;
  double delta_ = 0.0;
  bool planar_ = false;
  std::vector<CandidatePair> pairs_;
};

}  // namespace contactplan::contact
