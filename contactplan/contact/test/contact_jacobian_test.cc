// J_c against central finite differences of the witness points held fixed in their bodies, moved
// along each generalized velocity direction by Model::Integrate (free-body quaternions included),
// on test scenes and on every task in tasks/ at its start and at a perturbed configuration.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "contactplan/contact/contact_query.h"
#include "contactplan/contact/test/test_scene.h"
#include "contactplan/model/task.h"

namespace contactplan::contact {
namespace {

// Two free objects (a rotated box and a capsule) on a floor, touched by a 4-joint arm (hinges about
// different axes, one slide) with a sphere and a box link; robot–environment pairs on.
const char* kArmScene = R"(
<mujoco><compiler angle="radian"/><worldbody>
  <geom name="floor" type="plane" size="2 2 0.1"/>
  <body name="box" pos="0 0 0.05" quat="0.9 0.1 0.2 0.3"><freejoint/>
    <geom name="box" type="box" size="0.08 0.06 0.05"/></body>
  <body name="rod" pos="0.15 0.02 0.04" euler="0.3 1.4 0"><freejoint/>
    <geom name="rod" type="capsule" size="0.03 0.08"/></body>
  <body name="link1" pos="0 0 0.3">
    <joint name="j1" axis="0 0 1"/>
    <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.02"/>
    <body name="link2" pos="0.1 0 0" euler="0.4 0 0">
      <joint name="j2" axis="0 1 0"/>
      <geom type="box" pos="0.05 0 0" size="0.05 0.02 0.02"/>
      <body name="link3" pos="0.1 0 0">
        <joint name="j3" axis="0.6 0 0.8"/>
        <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
        <body name="tip" pos="0 0 -0.05">
          <joint name="j4" type="slide" axis="0 0 1"/>
          <geom name="tip" type="sphere" size="0.03"/>
        </body>
      </body>
    </body>
  </body>
</worldbody></mujoco>)";

const char* kArmTask = R"(
robot: {joints: [j1, j2, j3, j4], stiffness: 10}
objects: [box, rod]
contact: {detection_distance: 0.05, robot_environment: true}
start: {q_r: [0.3, 1.0, 0.5, -0.02]}
)";

const char* kPlanarTask = R"(
robot: {joints: [px, py], stiffness: 100}
objects: [box]
contact: {detection_distance: 0.03}
start: {q_r: [-0.12, 0.02], objects: {box: [0.01, 0.0, 0.3]}}
)";

void CheckScene(const std::shared_ptr<const model::Model>& model, const std::string& label,
                int min_contacts) {
  const ContactQuery query(model);
  const Eigen::VectorXd q_start = model->q_start();
  EXPECT_GE(test::ExpectJacobiansMatchFiniteDifferences(query, q_start, label + " at start"),
            min_contacts);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Eigen::VectorXd q = test::PerturbedConfiguration(*model, q_start, 0.03, seed);
    test::ExpectJacobiansMatchFiniteDifferences(query, q,
                                                label + " perturbed, seed " + std::to_string(seed));
  }
}

TEST(ContactJacobianTest, ArmAndFreeObjectsMatchFiniteDifferences) {
  CheckScene(test::LoadScene(kArmScene, kArmTask), "arm scene", 4);
}

TEST(ContactJacobianTest, PlanarPusherMatchesFiniteDifferences) {
  CheckScene(test::LoadScene(test::PlanarPusherMjcf(), kPlanarTask), "planar scene", 2);
}

TEST(ContactJacobianTest, AllegroClassHandMatchesFiniteDifferences) {
  CheckScene(test::LoadScene(test::AllegroClassHandMjcf(), test::AllegroClassHandTask()),
             "allegro-class hand", 3);
}

TEST(ContactJacobianTest, NormalRowPredictsSignedDistanceChange) {
  // Sphere tip 1 cm above the floor: φ(q ⊕ v dt) − φ(q) = dt nᵀ J_c v + O(dt²).
  const auto model = test::LoadScene(kArmScene, kArmTask);
  const ContactQuery query(model);
  model::Data data(model);
  const mjModel* m = model->mj();
  const int tip = mj_name2id(m, mjOBJ_GEOM, "tip");
  const int floor = mj_name2id(m, mjOBJ_GEOM, "floor");
  Eigen::VectorXd q = model->q_start();
  q.tail(4) << 0.0, 0.8, 0.3, 0.0;
  data.SetConfiguration(q);
  const double slide_z = data.mj()->xmat[9 * m->geom_bodyid[tip] + 8];  // World z of the j4 axis.
  q[model->nq() - 1] = -(data.mj()->geom_xpos[3 * tip + 2] - 0.04) / slide_z;
  auto tip_floor_phi = [&](const Eigen::VectorXd& at, Eigen::VectorXd* n_J) {
    data.SetConfiguration(at);
    ContactSet set;
    query.Compute(&data, &set);
    for (const Contact& c : set) {
      if (c.geom_a == floor && c.geom_b == tip) {
        if (n_J != nullptr) *n_J = c.J_c.transpose() * c.n_W;
        return c.phi;
      }
    }
    ADD_FAILURE() << "no tip-floor contact";
    return 0.0;
  };
  Eigen::VectorXd n_J;
  EXPECT_NEAR(tip_floor_phi(q, &n_J), 0.01, 1e-9);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(model->nv());
  v.tail(4) << 0.3, -0.5, 0.7, 0.2;
  constexpr double kDt = 1e-6;
  Eigen::VectorXd q_plus(model->nq()), q_minus(model->nq());
  model->Integrate(q, v, kDt, q_plus);
  model->Integrate(q, v, -kDt, q_minus);
  const double rate =
      (tip_floor_phi(q_plus, nullptr) - tip_floor_phi(q_minus, nullptr)) / (2 * kDt);
  EXPECT_NEAR(n_J.dot(v), rate, 1e-6);
  EXPECT_GT(std::abs(rate), 0.01) << "the test direction should move the tip";
}

TEST(ContactJacobianTest, EveryRepositoryTaskMatchesFiniteDifferences) {
  const std::vector<std::string> tasks = test::RepositoryTaskFiles();
  ASSERT_FALSE(tasks.empty()) << "no tasks/*.yaml under CONTACTPLAN_SOURCE_DIR";
  for (const std::string& file : tasks) {
    SCOPED_TRACE(file);
    const auto model = model::Model::Load(model::ParseTaskFile(file));
    const ContactQuery query(model);
    test::ExpectJacobiansMatchFiniteDifferences(query, model->q_start(), file + " at start");
    const Eigen::VectorXd q = test::PerturbedConfiguration(*model, model->q_start(), 0.02, 7);
    test::ExpectJacobiansMatchFiniteDifferences(query, q, file + " perturbed");
  }
}

}  // namespace
}  // namespace contactplan::contact
