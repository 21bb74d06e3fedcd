// Every benchmark task in tasks/ loads through ParseTaskFile + Model::Load with the specified DoF
// split, object kinds, masses and joint limits; its start configuration has no penetration deeper
// than 1 mm (MuJoCo's own collision detection, with the model's margins and again with δ margins),
// near-contact scenes start within δ of contact, and MuJoCo's second-order plant holds the start
// still under the position actuators.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "contactplan/model/model.h"
#include "contactplan/model/task.h"

namespace contactplan::model {
namespace {

namespace fs = std::filesystem;

struct Expected {
  int nq_o, nv_o, nq_r;
  std::vector<ObjectKind> kinds;
  double object_mass;           // Mass of the first object [kg].
  std::vector<double> gravity;  // The task's effective gravity.
  bool starts_near_contact;     // Some object–robot pair within δ at the start.
};

const std::map<std::string, Expected>& Scenes() {
  static const std::map<std::string, Expected> scenes = {
      {"planar_pusher_box", {3, 3, 2, {ObjectKind::kPlanar}, 0.1, {0, 0, 0}, true}},
      {"planar_pusher_sugar_box", {3, 3, 2, {ObjectKind::kPlanar}, 0.1, {0, 0, -9.81}, false}},
      {"planar_pusher_tee", {3, 3, 2, {ObjectKind::kPlanar}, 0.1, {0, 0, -9.81}, false}},
      {"planar_hand_ball", {3, 3, 4, {ObjectKind::kPlanar}, 1.0, {0, -9.81, 0}, true}},
      {"allegro_hand_ball", {7, 6, 16, {ObjectKind::kFree}, 0.1, {0, 0, -10}, true}},
      {"iiwa_bimanual_planar", {3, 3, 6, {ObjectKind::kPlanar}, 1.0, {0, 0, -9.8}, true}},
      {"iiwa_box", {7, 6, 7, {ObjectKind::kFree}, 0.5, {0, 0, -9.81}, true}},
  };
  return scenes;
}

std::string SourceDir() {
  const char* dir = std::getenv("CONTACTPLAN_SOURCE_DIR");
  return dir != nullptr ? dir : CONTACTPLAN_SOURCE_DIR_DEFAULT;
}

std::string TaskPath(const std::string& name) { return SourceDir() + "/tasks/" + name + ".yaml"; }

std::shared_ptr<const Model> LoadTask(const std::string& name) {
  return Model::Load(ParseTaskFile(TaskPath(name)));
}

// Contacts MuJoCo detects at the model's start configuration, with every geom margin set to
// `margin` (< 0: margins as loaded).
struct Detected {
  std::string geom1, geom2;
  int body1, body2;
  double dist;
};

std::vector<Detected> DetectAtStart(const Model& model, double margin) {
  mjModel* m = mj_copyModel(nullptr, model.mj());
  if (margin >= 0.0) {
    for (int g = 0; g < m->ngeom; ++g) {
      m->geom_margin[g] = margin;
      m->geom_gap[g] = 0.0;
    }
  }
  mjData* d = mj_makeData(m);
  model.ToQpos(model.q_start(), d->qpos);
  mj_forward(m, d);
  std::vector<Detected> out;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const char* n1 = mj_id2name(m, mjOBJ_GEOM, c.geom1);
    const char* n2 = mj_id2name(m, mjOBJ_GEOM, c.geom2);
    out.push_back(
        {n1 ? n1 : "?", n2 ? n2 : "?", m->geom_bodyid[c.geom1], m->geom_bodyid[c.geom2], c.dist});
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return out;
}

class SceneTest : public ::testing::TestWithParam<std::string> {};

TEST(Scenes, EveryTaskFileIsCoveredAndEverySceneHasATask) {
  std::set<std::string> found;
  for (const auto& entry : fs::directory_iterator(SourceDir() + "/tasks")) {
    if (entry.path().extension() == ".yaml") found.insert(entry.path().stem().string());
  }
  for (const auto& [name, expected] : Scenes()) {
    EXPECT_TRUE(found.count(name)) << "tasks/" << name << ".yaml is missing";
  }
  for (const std::string& name : found) {
    EXPECT_TRUE(Scenes().count(name)) << "tasks/" << name << ".yaml has no expectations here";
  }
}

TEST_P(SceneTest, LoadsWithTheSpecifiedSplit) {
  const Expected& e = Scenes().at(GetParam());
  const auto model = LoadTask(GetParam());
  EXPECT_EQ(model->task().name, GetParam());
  EXPECT_EQ(model->nq_o(), e.nq_o);
  EXPECT_EQ(model->nv_o(), e.nv_o);
  EXPECT_EQ(model->nq_r(), e.nq_r);
  EXPECT_EQ(model->nq(), e.nq_o + e.nq_r);
  EXPECT_EQ(model->nv(), e.nv_o + e.nq_r);
  // Every MuJoCo coordinate belongs to the task.
  EXPECT_EQ(model->mj()->nq, model->nq());
  EXPECT_EQ(model->mj()->nv, model->nv());
  ASSERT_EQ(model->objects().size(), e.kinds.size());
  for (size_t k = 0; k < e.kinds.size(); ++k) EXPECT_EQ(model->objects()[k].kind, e.kinds[k]);
  // One position actuator per robot joint, with kp = K_r (MuJoCo's plant uses them).
  const mjModel* m = model->mj();
  ASSERT_EQ(m->nu, model->nq_r());
  for (int i = 0; i < model->nq_r(); ++i) {
    int actuator = -1;
    for (int a = 0; a < m->nu; ++a) {
      if (m->actuator_trntype[a] == mjTRN_JOINT &&
          m->actuator_trnid[2 * a] == model->robot_joints()[i].joint_id) {
        actuator = a;
      }
    }
    ASSERT_GE(actuator, 0) << "no actuator on " << model->robot_joints()[i].name;
    EXPECT_DOUBLE_EQ(m->actuator_gainprm[mjNGAIN * actuator], model->K_r()[i])
        << model->robot_joints()[i].name;
    EXPECT_DOUBLE_EQ(m->actuator_biasprm[mjNBIAS * actuator + 1], -model->K_r()[i]);
  }
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(model->gravity()[k], e.gravity[k]);
  // The default goal names a task object.
  ASSERT_TRUE(model->task().goal.has_value());
  EXPECT_NE(model->FindObject(model->task().goal->object), nullptr);
}

TEST_P(SceneTest, ObjectMassAndJointLimits) {
  const Expected& e = Scenes().at(GetParam());
  const auto model = LoadTask(GetParam());
  const ObjectInfo& object = model->objects().front();
  EXPECT_NEAR(model->mj()->body_subtreemass[object.body_id], e.object_mass, 1e-9);
  EXPECT_NEAR(object.mass, e.object_mass, 1e-9);
  for (int i = 0; i < model->nq_r(); ++i) {
    const RobotJointInfo& joint = model->robot_joints()[i];
    EXPECT_TRUE(joint.limited) << joint.name;
    EXPECT_LT(joint.lower, joint.upper) << joint.name;
    const double q = model->q_start()[model->nq_o() + i];
    EXPECT_GT(q, joint.lower) << joint.name << " starts at its lower limit or below";
    EXPECT_LT(q, joint.upper) << joint.name << " starts at its upper limit or above";
  }
}

TEST_P(SceneTest, StartHasNoDeepPenetration) {
  const auto model = LoadTask(GetParam());
  const double delta = model->task().contact.detection_distance;
  for (double margin : {-1.0, delta}) {
    for (const Detected& c : DetectAtStart(*model, margin)) {
      EXPECT_GT(c.dist, -1e-3) << c.geom1 << " / " << c.geom2 << " at margin " << margin;
    }
  }
}

TEST_P(SceneTest, NearContactScenesStartWithinDelta) {
  const Expected& e = Scenes().at(GetParam());
  const auto model = LoadTask(GetParam());
  const double delta = model->task().contact.detection_distance;
  std::set<int> object_bodies;
  for (const ObjectInfo& o : model->objects()) object_bodies.insert(o.body_id);
  const mjModel* m = model->mj();
  auto is_robot = [&](int body) {
    return body > 0 && m->body_dofnum[body] > 0 && !object_bodies.count(body);
  };
  double closest = 1e9;
  for (const Detected& c : DetectAtStart(*model, delta)) {
    const bool pair = (object_bodies.count(c.body1) && is_robot(c.body2)) ||
                      (object_bodies.count(c.body2) && is_robot(c.body1));
    if (pair) closest = std::min(closest, c.dist);
  }
  if (e.starts_near_contact) {
    EXPECT_LT(closest, delta) << "no robot link within δ of an object at the start";
    EXPECT_GT(closest, 0.0) << "the robot starts touching or inside an object";
  } else {
    EXPECT_EQ(closest, 1e9) << "the pusher starts within δ of the slider";
  }
}

TEST_P(SceneTest, MujocoPlantHoldsTheStart) {
  const auto model = LoadTask(GetParam());
  mjModel* m = mj_copyModel(nullptr, model->mj());
  mjData* d = mj_makeData(m);
  model->ToQpos(model->q_start(), d->qpos);
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = d->qpos[m->jnt_qposadr[m->actuator_trnid[2 * a]]];
  const int steps = static_cast<int>(0.5 / m->opt.timestep);
  for (int k = 0; k < steps; ++k) mj_step(m, d);
  Eigen::VectorXd q(model->nq());
  model->FromQpos(d->qpos, q);
  for (int i = 0; i < model->nq(); ++i)
    ASSERT_TRUE(std::isfinite(q[i])) << model->CoordinateName(i);
  for (int w = 0; w < mjNWARNING; ++w) EXPECT_EQ(d->warning[w].number, 0) << "MuJoCo warning " << w;
  // Objects stay put (2 mm, 0.01 rad); robot joints stay near their commands (sag under gravity).
  for (int i = 0; i < model->nq_o(); ++i) {
    EXPECT_NEAR(q[i], model->q_start()[i], 2e-3) << model->CoordinateName(i);
  }
  for (int i = model->nq_o(); i < model->nq(); ++i) {
    EXPECT_NEAR(q[i], model->q_start()[i], 0.15) << model->CoordinateName(i);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}

std::vector<std::string> SceneNames() {
  std::vector<std::string> names;
  for (const auto& [name, expected] : Scenes()) names.push_back(name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Benchmark, SceneTest, ::testing::ValuesIn(SceneNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace contactplan::model
