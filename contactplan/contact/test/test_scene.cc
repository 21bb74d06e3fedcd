#include "contactplan/contact/test/test_scene.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "contactplan/model/task.h"

namespace contactplan::contact::test {
namespace fs = std::filesystem;

std::string WriteScene(const std::string& mjcf, const std::string& task_yaml) {
  static std::atomic<int> counter{0};
  const fs::path dir =
      fs::path(::testing::TempDir()) /
      ("contact_scene_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::create_directories(dir);
  std::ofstream(dir / "scene.xml") << mjcf;
  std::ofstream(dir / "task.yaml") << "model: scene.xml\n" << task_yaml;
  return (dir / "task.yaml").string();
}

std::shared_ptr<const model::Model> LoadScene(const std::string& mjcf,
                                              const std::string& task_yaml) {
  return model::Model::Load(model::ParseTaskFile(WriteScene(mjcf, task_yaml)));
}

std::vector<std::string> RepositoryTaskFiles() {
  std::vector<std::string> files;
  const char* root = std::getenv("CONTACTPLAN_SOURCE_DIR");
  if (root == nullptr)
    throw std::runtime_error("CONTACTPLAN_SOURCE_DIR is not set (ctest sets it)");
  const fs::path tasks = fs::path(root) / "tasks";
  // Task files only: tasks/goals/ holds goal generators, not tasks.
  for (const auto& entry : fs::directory_iterator(tasks)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error("no task files in " + tasks.string());
  return files;
}

namespace {

constexpr const char* kFingers[] = {"index", "middle", "ring", "thumb"};

// One finger: a base link (abduction about x), then proximal, medial and distal links flexing
// about y, each a box 19.6 mm × 27.5 mm in cross-section, and a spherical tip.
void AppendFinger(std::ostringstream& xml, const std::string& name, const std::string& pos,
                  const std::string& euler) {
  const double lengths[] = {0.0164, 0.054, 0.0384, 0.0267};
  xml << "<body name='" << name << "_base' pos='" << pos << "' euler='" << euler << "'>\n"
      << "<joint name='" << name << "_j0' axis='1 0 0' range='-0.47 0.47'/>\n"
      << "<geom type='box' size='0.0098 0.01375 " << lengths[0] / 2 << "' pos='0 0 "
      << lengths[0] / 2 << "'/>\n";
  for (int k = 1; k < 4; ++k) {
    xml << "<body name='" << name << "_link" << k << "' pos='0 0 " << lengths[k - 1] << "'>\n"
        << "<joint name='" << name << "_j" << k << "' axis='0 1 0' range='-0.3 1.7'/>\n"
        << "<geom type='box' size='0.0098 0.01375 " << lengths[k] / 2 << "' pos='0 0 "
        << lengths[k] / 2 << "'/>\n";
  }
  xml << "<geom type='sphere' size='0.012' pos='0 0 " << lengths[3] << "'/>\n";
  xml << "</body></body></body></body>\n";
}

}  // namespace

std::string PlanarPusherMjcf() {
  return R"(
<mujoco><worldbody>
  <geom name="table" type="plane" size="2 2 0.1"/>
  <body name="box" pos="0 0 0.05">
    <joint name="bx" type="slide" axis="1 0 0"/><joint name="by" type="slide" axis="0 1 0"/>
    <joint name="bt" type="hinge" axis="0 0 1"/>
    <geom name="box" type="box" size="0.1 0.06 0.05"/></body>
  <body name="pusher" pos="0 0 0.05">
    <joint name="px" type="slide" axis="1 0 0"/><joint name="py" type="slide" axis="0 1 0"/>
    <geom name="pusher" type="cylinder" size="0.015 0.04"/></body>
</worldbody></mujoco>)";
}

std::string AllegroClassHandMjcf() {
  std::ostringstream xml;
  xml << "<mujoco model='allegro_class'>\n<compiler angle='radian' "
         "autolimits='true'/>\n<worldbody>\n"
      << "<body name='palm'><geom name='palm' type='box' size='0.0204 0.0565 0.0475' "
         "pos='0 0 -0.0475'/>\n";
  AppendFinger(xml, kFingers[0], "0 0.0435 0", "0 0 0");
  AppendFinger(xml, kFingers[1], "0 0 0", "0 0 0");
  AppendFinger(xml, kFingers[2], "0 -0.0435 0", "0 0 0");
  AppendFinger(xml, kFingers[3], "0.02 0.03 -0.07", "0 1.0472 -1.5708");
  xml << "</body>\n"
      << "<body name='ball' pos='0.095 0 0.045'><freejoint/>"
         "<geom name='ball' type='sphere' size='0.06' mass='0.1'/></body>\n"
      << "</worldbody>\n</mujoco>\n";
  return xml.str();
}

std::string AllegroClassHandTask() {
  std::ostringstream task;
  task << "robot:\n  joints: [";
  for (int f = 0; f < 4; ++f) {
    for (int k = 0; k < 4; ++k) task << (f + k > 0 ? ", " : "") << kFingers[f] << "_j" << k;
  }
  task << "]\n  stiffness: 100\nobjects: [ball]\ncontact: {detection_distance: 0.03}\n"
       << "start:\n  q_r: [0, 0.5, 0.5, 0.4, 0, 0.5, 0.5, 0.4, 0, 0.5, 0.5, 0.4, 0.3, 0.5, 0.5, "
          "0.4]\n";
  return task.str();
}

Eigen::VectorXd PerturbedConfiguration(const model::Model& model, const Eigen::VectorXd& q,
                                       double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, sigma);
  Eigen::VectorXd v(model.nv());
  for (int j = 0; j < model.nv(); ++j) v[j] = normal(rng);
  Eigen::VectorXd q_next(model.nq());
  model.Integrate(q, v, 1.0, q_next);
  return q_next;
}

namespace {

// Position of the material point of `body` that is at p_W in configuration `at`, in `now`.
Eigen::Vector3d MovePoint(const mjData* at, const mjData* now, int body,
                          const Eigen::Vector3d& p_W) {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WB(at->xmat + 9 * body);
  const Eigen::Map<const Eigen::Vector3d> p_WBo(at->xpos + 3 * body);
  const Eigen::Vector3d p_BP = R_WB.transpose() * (p_W - p_WBo);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WB_now(now->xmat +
                                                                                9 * body);
  const Eigen::Map<const Eigen::Vector3d> p_WBo_now(now->xpos + 3 * body);
  return p_WBo_now + R_WB_now * p_BP;
}

}  // namespace

int ExpectJacobiansMatchFiniteDifferences(const ContactQuery& query, const Eigen::VectorXd& q,
                                          const std::string& label) {
  const model::Model& model = query.model();
  model::Data data(query.model_ptr()), plus(query.model_ptr()), minus(query.model_ptr());
  data.SetConfiguration(q);
  ContactSet contacts;
  query.Compute(&data, &contacts);
  EXPECT_TRUE(contacts.has_jacobian());
  constexpr double kStep = 1e-6;
  constexpr double kTolerance = 1e-6;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv());
  Eigen::VectorXd q_plus(model.nq()), q_minus(model.nq());
  for (int j = 0; j < model.nv(); ++j) {
    v.setZero();
    v[j] = 1.0;
    model.Integrate(q, v, kStep, q_plus);
    model.Integrate(q, v, -kStep, q_minus);
    plus.SetConfiguration(q_plus);
    minus.SetConfiguration(q_minus);
    for (const Contact& c : contacts) {
      const Eigen::Vector3d r_plus = MovePoint(data.mj(), plus.mj(), c.body_b, c.p_WB) -
                                     MovePoint(data.mj(), plus.mj(), c.body_a, c.p_WA);
      const Eigen::Vector3d r_minus = MovePoint(data.mj(), minus.mj(), c.body_b, c.p_WB) -
                                      MovePoint(data.mj(), minus.mj(), c.body_a, c.p_WA);
      const Eigen::Vector3d fd = (r_plus - r_minus) / (2 * kStep);
      EXPECT_LT((c.J_c.col(j) - fd).norm(), kTolerance)
          << label << ": geoms " << c.geom_a << "-" << c.geom_b << ", v[" << j
          << "]: J_c = " << c.J_c.col(j).transpose() << ", finite difference = " << fd.transpose();
    }
  }
  return contacts.size();
}

int BodyOwner(const model::Model& model, int body) {
  const mjModel* m = model.mj();
  for (int b = body; b > 0; b = m->body_parentid[b]) {
    for (size_t k = 0; k < model.objects().size(); ++k) {
      if (model.objects()[k].body_id == b) return static_cast<int>(k);
    }
    for (const model::RobotJointInfo& joint : model.robot_joints()) {
      if (m->jnt_bodyid[joint.joint_id] == b) return -1;
    }
  }
  return -2;
}

void ExpectContactInvariants(const ContactQuery& query, const ContactSet& contacts,
                             const std::string& label) {
  const model::Model& model = query.model();
  const mjModel* m = model.mj();
  for (const Contact& c : contacts) {
    const std::string where = label + ": geoms " + std::to_string(c.geom_a) + "-" +
                              std::to_string(c.geom_b) + " (" + PairCategoryName(c.category) + ")";
    EXPECT_LT(c.phi, query.detection_distance()) << where;
    EXPECT_NEAR(c.n_W.norm(), 1.0, 1e-9) << where;
    EXPECT_LT((c.p_WB - c.p_WA - c.phi * c.n_W).norm(), 1e-9) << where;
    EXPECT_NEAR(c.t1_W.norm(), 1.0, 1e-12) << where;
    EXPECT_NEAR(c.t2_W.norm(), 1.0, 1e-12) << where;
    EXPECT_NEAR(c.n_W.dot(c.t1_W), 0.0, 1e-12) << where;
    EXPECT_NEAR(c.n_W.dot(c.t2_W), 0.0, 1e-12) << where;
    EXPECT_LT((c.n_W.cross(c.t1_W) - c.t2_W).norm(), 1e-12) << where;
    EXPECT_TRUE(std::isfinite(c.mu) && c.mu > 0.0) << where << ": mu = " << c.mu;
    EXPECT_EQ(m->geom_bodyid[c.geom_a], c.body_a) << where;
    EXPECT_EQ(m->geom_bodyid[c.geom_b], c.body_b) << where;
    const int owner_a = BodyOwner(model, c.body_a), owner_b = BodyOwner(model, c.body_b);
    EXPECT_EQ(c.object_a, owner_a >= 0 ? owner_a : -1) << where;
    EXPECT_EQ(c.object_b, owner_b >= 0 ? owner_b : -1) << where;
    switch (c.category) {
      case PairCategory::kObjectEnvironment:
        EXPECT_TRUE(owner_a == -2 && owner_b >= 0) << where;
        break;
      case PairCategory::kObjectRobot:
        EXPECT_TRUE(owner_a == -1 && owner_b >= 0) << where;
        break;
      case PairCategory::kObjectObject:
        EXPECT_TRUE(owner_a >= 0 && owner_b > owner_a) << where;
        break;
      case PairCategory::kRobotEnvironment:
        EXPECT_TRUE(owner_a == -2 && owner_b == -1) << where;
        EXPECT_TRUE(model.task().contact.robot_environment) << where;
        break;
    }
  }
}

std::vector<ReferenceContact> MujocoMarginContacts(const model::Model& model,
                                                   const Eigen::VectorXd& q) {
  const double delta = model.task().contact.detection_distance;
  mjModel* m = mj_copyModel(nullptr, model.mj());
  for (int g = 0; g < m->ngeom; ++g) {
    m->geom_margin[g] = delta;
    m->geom_gap[g] = 0.0;
  }
  for (int p = 0; p < m->npair; ++p) m->pair_margin[p] = delta;
  m->opt.disableflags |= mjDSBL_FILTERPARENT;
  m->nconmax = 5000;  // MuJoCo's default buffer (100) would overflow with finger-finger pairs.
  mjData* d = mj_makeData(m);
  EXPECT_NE(d, nullptr);
  if (d == nullptr) {
    mj_deleteModel(m);
    return {};
  }
  model.ToQpos(q, d->qpos);
  mj_kinematics(m, d);
  mj_collision(m, d);
  std::vector<ReferenceContact> contacts;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& con = d->contact[i];
    if (!(con.dist < delta)) continue;
    contacts.push_back({std::min(con.geom1, con.geom2), std::max(con.geom1, con.geom2), con.dist});
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return contacts;
}

}  // namespace contactplan::contact::test
