// contactplan/contact/test/test_scene.h
//
// Helpers for the contact tests: scenes written to temporary files, the repository's task files, an
// Allegro-class hand, and independent reference checks (finite differences of material points,
// MuJoCo's own collision pipeline with every geom margin set to δ).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/contact/contact_query.h"
#include "contactplan/model/model.h"

namespace contactplan::contact::test {

// Writes `mjcf` and a task file (`task_yaml` plus a `model:` line naming the MJCF) into a fresh
// temporary directory and loads the task.
std::shared_ptr<const model::Model> LoadScene(const std::string& mjcf,
                                              const std::string& task_yaml);

// The same files, returned as the task path (for tests that parse the task themselves).
std::string WriteScene(const std::string& mjcf, const std::string& task_yaml);

// Every tasks/**/*.yaml under $CONTACTPLAN_SOURCE_DIR, sorted (empty when there are none).
std::vector<std::string> RepositoryTaskFiles();

// A 16-joint Allegro-class hand (fixed palm, four fingers of four hinge joints, box links 27.5 mm
// wide on a 43.5 mm pitch, so neighbouring fingers are closer than δ = 0.03 m) holding a free ball
// of radius 0.06 m, and its task text (joints `<finger>_j<k>`, object `ball`).
std::string AllegroClassHandMjcf();
std::string AllegroClassHandTask();

// A planar box (slide x, slide y, hinge z; geom and body `box`) on a `table` plane and a cylinder
// `pusher` on two slides (`px`, `py`).
std::string PlanarPusherMjcf();

// q ⊕ v with v ~ N(0, σ²) per coordinate (deterministic for `seed`).
Eigen::VectorXd PerturbedConfiguration(const model::Model& model, const Eigen::VectorXd& q,
                                       double sigma, unsigned seed);

// For every contact at q: J_c(:, j) against the central difference, along v = e_j integrated by
// Model::Integrate, of p_WB − p_WA with both witness points fixed in their bodies. Returns the
// number of contacts checked.
int ExpectJacobiansMatchFiniteDifferences(const ContactQuery& query, const Eigen::VectorXd& q,
                                          const std::string& label);

// φ < δ, unit normal, p_WB − p_WA = φ n, orthonormal right-handed (n, t1, t2), finite μ > 0, and
// categories consistent with the geoms' owners (no robot self-pairs, robot–environment only when
// the task asks for it).
void ExpectContactInvariants(const ContactQuery& query, const ContactSet& contacts,
                             const std::string& label);

// One contact of MuJoCo's own pipeline (mj_collision on a copy of the model whose geom margins are
// all δ, parent filter off), as a sorted geom pair and its distance.
struct ReferenceContact {
  int geom1, geom2;
  double dist;
};
// MuJoCo's contacts at q, all of them (robot self-pairs included), with dist < δ.
std::vector<ReferenceContact> MujocoMarginContacts(const model::Model& model,
                                                   const Eigen::VectorXd& q);

// Owner of a body as the contact model defines it: −2 environment, −1 robot, k ≥ 0 object k.
int BodyOwner(const model::Model& model, int body);

}  // namespace contactplan::contact::test
