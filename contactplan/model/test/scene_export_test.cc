// SceneJson and BodyPosesJson against independent references: the planar joint triple and the
// pusher's slides by hand, every task's bodies by composing the joint transforms of the mjModel
// ourselves (body offset, then per joint X(p_joint) R(axis, q − q0) X(−p_joint) or a slide along
// the axis, a free joint absolute), and a mesh's vertices against the MJCF that declared them.
#include "contactplan/model/scene_export.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "contactplan/model/task.h"

namespace contactplan::model {
namespace {

namespace fs = std::filesystem;

std::string SourceDir() {
  const char* dir = std::getenv("CONTACTPLAN_SOURCE_DIR");
  return dir != nullptr ? dir : CONTACTPLAN_SOURCE_DIR_DEFAULT;
}

std::shared_ptr<const Model> LoadTask(const std::string& name) {
  return Model::Load(ParseTaskFile(SourceDir() + "/tasks/" + name + ".yaml"));
}

Eigen::Vector3d Position(const nlohmann::json& pose) {
  return {pose[0].get<double>(), pose[1].get<double>(), pose[2].get<double>()};
}

Eigen::Quaterniond Orientation(const nlohmann::json& pose) {
  return Eigen::Quaterniond(pose[3].get<double>(), pose[4].get<double>(), pose[5].get<double>(),
                            pose[6].get<double>());
}

// Angle of the rotation between two unit quaternions [rad].
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

int BodyRow(const nlohmann::json& poses, const std::string& body) {
  const auto& bodies = poses["bodies"];
  for (size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i] == body) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no body " << body << " in " << bodies.dump();
  return 0;
}

TEST(SceneExportTest, PlanarTripleAndSlidesGiveTheHandComputedPoses) {
  const auto model = LoadTask("planar_pusher_box");
  Data data(model);
  // q = (box x, y, θ, pusher x, y); both bodies sit at z = 0.025 (models/planar_pusher_box.xml).
  Eigen::VectorXd q(5);
  q << 0.03, -0.02, 0.7, -0.1, 0.04;
  const nlohmann::json poses = BodyPosesJson(*model, data, {model->q_start(), q});
  ASSERT_EQ(poses["poses"].size(), 2u);
  const nlohmann::json& frame = poses["poses"][1];
  const nlohmann::json& box = frame[BodyRow(poses, "box")];
  EXPECT_LT((Position(box) - Eigen::Vector3d(0.03, -0.02, 0.025)).norm(), 1e-12) << box.dump();
  const Eigen::Quaterniond yaw(std::cos(0.35), 0, 0, std::sin(0.35));
  EXPECT_LT(AngleBetween(Orientation(box), yaw), 1e-12) << box.dump();
  const nlohmann::json& pusher = frame[BodyRow(poses, "pusher")];
  EXPECT_LT((Position(pusher) - Eigen::Vector3d(-0.1, 0.04, 0.025)).norm(), 1e-12) << pusher.dump();
  EXPECT_LT(AngleBetween(Orientation(pusher), Eigen::Quaterniond::Identity()), 1e-12);
  // The table plane is on the world body, which is listed with the identity pose.
  EXPECT_LT(Position(frame[BodyRow(poses, "world")]).norm(), 1e-15);
}

// X_WB of every body by composing the model's body offsets and joint transforms at qpos.
std::vector<Eigen::Isometry3d> ComposeBodyPoses(const mjModel* m, const double* qpos) {
  std::vector<Eigen::Isometry3d> X_WB(m->nbody, Eigen::Isometry3d::Identity());
  for (int b = 1; b < m->nbody; ++b) {
    Eigen::Isometry3d X = X_WB[m->body_parentid[b]];
    X.translate(
        Eigen::Vector3d(m->body_pos[3 * b], m->body_pos[3 * b + 1], m->body_pos[3 * b + 2]));
    X.rotate(Eigen::Quaterniond(m->body_quat[4 * b], m->body_quat[4 * b + 1],
                                m->body_quat[4 * b + 2], m->body_quat[4 * b + 3]));
    for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      const double* q = qpos + m->jnt_qposadr[j];
      const double* q0 = m->qpos0 + m->jnt_qposadr[j];
      const Eigen::Vector3d axis(m->jnt_axis[3 * j], m->jnt_axis[3 * j + 1],
                                 m->jnt_axis[3 * j + 2]);
      const Eigen::Vector3d anchor(m->jnt_pos[3 * j], m->jnt_pos[3 * j + 1], m->jnt_pos[3 * j + 2]);
      switch (m->jnt_type[j]) {
        case mjJNT_FREE:
          X = Eigen::Isometry3d::Identity();
          X.translate(Eigen::Vector3d(q[0], q[1], q[2]));
          X.rotate(Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized());
          break;
        case mjJNT_BALL:
          X.translate(anchor);
          X.rotate(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized());
          X.translate(-anchor);
          break;
        case mjJNT_HINGE:
          X.translate(anchor);
          X.rotate(Eigen::AngleAxisd(q[0] - q0[0], axis));
          X.translate(-anchor);
          break;
        case mjJNT_SLIDE:
          X.translate((q[0] - q0[0]) * axis);
          break;
      }
    }
    X_WB[b] = X;
  }
  return X_WB;
}

// A configuration drawn uniformly inside the robot's joint limits (±1 where unlimited), objects
// within ±0.1 m and ±π of their start, free objects with a random unit quaternion.
Eigen::VectorXd RandomConfiguration(const Model& model, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd q = model.q_start();
  for (const ObjectInfo& object : model.objects()) {
    for (int i = 0; i < 3; ++i) q[object.q_index + i] += 0.1 * unit(*rng);
    if (object.kind == ObjectKind::kPlanar) {
      q[object.q_index + 2] = M_PI * unit(*rng);
    } else {
      Eigen::Vector4d quat(unit(*rng), unit(*rng), unit(*rng), unit(*rng));
      q.segment<4>(object.q_index + 3) = quat.normalized();
    }
  }
  for (const RobotJointInfo& joint : model.robot_joints()) {
    const double lower = joint.limited ? joint.lower : -1.0;
    const double upper = joint.limited ? joint.upper : 1.0;
    q[joint.q_index] = lower + 0.5 * (unit(*rng) + 1.0) * (upper - lower);
  }
  return q;
}

TEST(SceneExportTest, BodyPosesMatchComposedJointTransformsOnEveryTask) {
  int tasks = 0;
  for (const auto& entry : fs::directory_iterator(SourceDir() + "/tasks")) {
    if (entry.path().extension() != ".yaml") continue;
    ++tasks;
    const std::string name = entry.path().stem().string();
    const auto model = LoadTask(name);
    Data data(model);
    std::mt19937 rng(7);
    std::vector<Eigen::VectorXd> qs;
    for (int k = 0; k < 5; ++k) qs.push_back(RandomConfiguration(*model, &rng));
    const nlohmann::json poses = BodyPosesJson(*model, data, qs);
    const mjModel* m = model->mj();
    std::vector<double> qpos(m->nq);
    for (size_t k = 0; k < qs.size(); ++k) {
      model->ToQpos(qs[k], qpos.data());
      const std::vector<Eigen::Isometry3d> X_WB = ComposeBodyPoses(m, qpos.data());
      int row = 0;
      for (int b = 0; b < m->nbody; ++b) {
        if (m->body_geomnum[b] == 0) continue;
        const nlohmann::json& pose = poses["poses"][k][row++];
        const Eigen::Quaterniond expected(X_WB[b].rotation());
        EXPECT_LT((Position(pose) - X_WB[b].translation()).norm(), 1e-9)
            << name << " body " << b << " q " << k << ": " << pose.dump() << " vs "
            << X_WB[b].translation().transpose();
        EXPECT_LT(AngleBetween(Orientation(pose), expected), 1e-9)
            << name << " body " << b << " q " << k << ": " << pose.dump();
      }
      EXPECT_EQ(row, static_cast<int>(poses["bodies"].size()));
    }
  }
  EXPECT_GE(tasks, 7);
}

TEST(SceneExportTest, GeomsCarryTheirMjcfShapeBodyAndColour) {
  const auto model = LoadTask("planar_pusher_box");
  const nlohmann::json scene = SceneJson(*model);
  ASSERT_EQ(scene["geoms"].size(), static_cast<size_t>(model->mj()->ngeom));
  EXPECT_TRUE(scene["meshes"].empty());
  for (const nlohmann::json& geom : scene["geoms"]) {
    if (geom["name"] == "box") {
      EXPECT_EQ(geom["type"], "box");
      EXPECT_EQ(geom["body"], "box");
      EXPECT_EQ(geom["size"], nlohmann::json({0.05, 0.05, 0.025}));
      EXPECT_NEAR(geom["rgba"][0].get<double>(), 0.85, 1e-6);
    } else if (geom["name"] == "pusher_visual") {
      EXPECT_EQ(geom["type"], "cylinder");
      EXPECT_EQ(geom["body"], "pusher");
      EXPECT_EQ(geom["group"], 1);
    } else if (geom["name"] == "table") {
      EXPECT_EQ(geom["type"], "plane");
      EXPECT_EQ(geom["body"], "world");
    }
  }
}

// A free tetrahedron declared by its vertices and faces in the MJCF, and a slide-joint finger.
constexpr char kMeshScene[] = R"(<mujoco model="mesh_scene">
  <compiler autolimits="true"/>
  <asset>
    <mesh name="tetrahedron" vertex="0 0 0  0.1 0 0  0 0.1 0  0 0 0.1" face="0 2 1  0 1 3  0 3 2  1 2 3"/>
  </asset>
  <worldbody>
    <body name="tet" pos="0.2 0 0.1">
      <freejoint name="tet_free"/>
      <geom name="tet" type="mesh" mesh="tetrahedron" pos="0.01 0.02 0.03"/>
    </body>
    <body name="finger">
      <joint name="finger_x" type="slide" axis="1 0 0" range="-1 1"/>
      <geom name="finger" type="sphere" size="0.01" pos="-0.3 0 0"/>
    </body>
  </worldbody>
  <actuator><position joint="finger_x" kp="10"/></actuator>
</mujoco>
)";

constexpr char kMeshTask[] = R"(name: mesh_scene
model: mesh_scene.xml
robot: {joints: [finger_x], stiffness: [10]}
objects: [tet]
)";

TEST(SceneExportTest, MeshVerticesPlacedByTheGeomPoseAreTheMjcfVertices) {
  const fs::path dir =
      fs::temp_directory_path() / ("scene_export_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "mesh_scene.xml") << kMeshScene;
  std::ofstream(dir / "mesh_scene.yaml") << kMeshTask;
  const auto model = Model::Load(ParseTaskFile((dir / "mesh_scene.yaml").string()));
  fs::remove_all(dir);

  const nlohmann::json scene = SceneJson(*model);
  ASSERT_EQ(scene["meshes"].size(), 1u);
  const nlohmann::json& mesh = scene["meshes"][0];
  EXPECT_EQ(mesh["name"], "tetrahedron");
  ASSERT_EQ(mesh["vertices"].size(), 12u);
  ASSERT_EQ(mesh["faces"].size(), 12u);
  for (const nlohmann::json& index : mesh["faces"]) {
    EXPECT_GE(index.get<int>(), 0);
    EXPECT_LT(index.get<int>(), 4);
  }
  const nlohmann::json* geom = nullptr;
  for (const nlohmann::json& g : scene["geoms"]) {
    if (g["name"] == "tet") geom = &g;
  }
  ASSERT_NE(geom, nullptr);
  EXPECT_EQ((*geom)["type"], "mesh");
  EXPECT_EQ((*geom)["mesh"], 0);
  const Eigen::Vector3d p_BG((*geom)["pos"][0].get<double>(), (*geom)["pos"][1].get<double>(),
                             (*geom)["pos"][2].get<double>());
  const Eigen::Quaterniond R_BG((*geom)["quat"][0].get<double>(), (*geom)["quat"][1].get<double>(),
                                (*geom)["quat"][2].get<double>(), (*geom)["quat"][3].get<double>());
  // MuJoCo recentres and realigns the mesh; X_BG undoes that, so each exported vertex lands on one
  // MJCF vertex shifted by the MJCF geom position.
  const std::vector<Eigen::Vector3d> declared = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}};
  std::vector<bool> hit(declared.size(), false);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d v(mesh["vertices"][3 * i].get<double>(),
                            mesh["vertices"][3 * i + 1].get<double>(),
                            mesh["vertices"][3 * i + 2].get<double>());
    const Eigen::Vector3d p_BV = p_BG + R_BG * v - Eigen::Vector3d(0.01, 0.02, 0.03);
    bool matched = false;
    for (size_t j = 0; j < declared.size(); ++j) {
      if ((p_BV - declared[j]).norm() < 1e-6) hit[j] = matched = true;
    }
    EXPECT_TRUE(matched) << "vertex " << i << " at " << p_BV.transpose();
  }
  for (size_t j = 0; j < declared.size(); ++j) EXPECT_TRUE(hit[j]) << "declared vertex " << j;
}

}  // namespace
}  // namespace contactplan::model
