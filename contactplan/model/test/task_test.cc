// Task-file parsing and model loading: every bad input is an InputError naming file, field, line.
#include "contactplan/model/task.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "contactplan/io/error.h"
#include "contactplan/model/model.h"

namespace contactplan::model {
namespace {

// A free ball and a planar box pushed by a two-joint (slide x, slide y) pusher.
constexpr char kMjcf[] = R"(<mujoco model="test">
  <compiler autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="ground" type="plane" size="1 1 0.1"/>
    <body name="pusher" pos="0 0 0.05">
      <joint name="px" type="slide" axis="1 0 0" range="-1 1"/>
      <joint name="py" type="slide" axis="0 1 0" range="-1 1"/>
      <geom name="tip" type="sphere" size="0.015" mass="0.1"/>
    </body>
    <body name="box" pos="0.2 0 0.05">
      <joint name="bx" type="slide" axis="1 0 0"/>
      <joint name="by" type="slide" axis="0 1 0"/>
      <joint name="bt" type="hinge" axis="0 0 1"/>
      <geom name="box_geom" type="box" size="0.05 0.05 0.05" mass="0.5"/>
    </body>
    <body name="ball" pos="0 0.3 0.1">
      <freejoint/>
      <geom name="ball_geom" type="sphere" size="0.1" mass="2"/>
    </body>
  </worldbody>
</mujoco>
)";

constexpr char kTask[] = R"(model: scene.xml
robot:
  joints: [px, py]
  stiffness: [100, 50]
objects: [box, ball]
sim:
  h: 0.05
start:
  q_r: [-0.1, 0.0]
  objects:
    box: [0.25, 0.0, 0.1]
goal:
  object: box
  position: [0.4, 0.1]
  yaw: 0.3
seed: 4
)";

class TaskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("contactplan_task_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    Write("scene.xml", kMjcf);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  // Expects loading `text` (with `overrides`) to fail naming `field`; returns the message.
  std::string ExpectInputError(const std::string& text, const std::string& field,
                               const std::vector<std::string>& overrides = {}) {
    const std::string path = Write("task.yaml", text);
    try {
      Model::Load(ParseTaskFile(path, overrides));
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "expected an InputError for field " << field;
    return "";
  }

  static std::string Replace(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  }

  std::filesystem::path dir_;
};

TEST_F(TaskTest, LoadsFieldsAndSplitsCoordinatesIntoObjectsThenRobot) {
  const auto model = Model::Load(ParseTaskFile(Write("task.yaml", kTask)));
  EXPECT_EQ(model->nq_o(), 3 + 7);
  EXPECT_EQ(model->nv_o(), 3 + 6);
  EXPECT_EQ(model->nq_r(), 2);
  EXPECT_EQ(model->nq(), 12);
  EXPECT_EQ(model->nv(), 11);
  EXPECT_EQ(model->objects()[0].kind, ObjectKind::kPlanar);
  EXPECT_EQ(model->objects()[1].kind, ObjectKind::kFree);
  EXPECT_DOUBLE_EQ(model->objects()[1].mass, 2.0);
  EXPECT_DOUBLE_EQ(model->K_r()[0], 100.0);
  EXPECT_DOUBLE_EQ(model->K_r()[1], 50.0);
  EXPECT_DOUBLE_EQ(model->task().sim.h, 0.05);
  EXPECT_EQ(model->task().seed, 4);
  ASSERT_TRUE(model->task().goal.has_value());
  EXPECT_DOUBLE_EQ(*model->task().goal->yaw, 0.3);
  // Start: task values where given, else the body's qpos0 (ball at its MJCF position).
  const Eigen::VectorXd& q = model->q_start();
  EXPECT_DOUBLE_EQ(q[0], 0.25);
  EXPECT_DOUBLE_EQ(q[2], 0.1);
  EXPECT_DOUBLE_EQ(q[3 + 1], 0.3);
  EXPECT_DOUBLE_EQ(q[3 + 3], 1.0);
  EXPECT_DOUBLE_EQ(q[10], -0.1);
  EXPECT_EQ(model->CoordinateName(2), "box.theta");
  EXPECT_EQ(model->CoordinateName(6), "ball.qw");
  EXPECT_EQ(model->CoordinateName(11), "py");
}

TEST_F(TaskTest, OverridesReplaceFieldsBeforeValidation) {
  const auto task =
      ParseTaskFile(Write("task.yaml", kTask),
                    {"goal.yaw=1.2", "seed=7", "sim.kappa=500", "goal.position=[0, 0.2]"});
  EXPECT_DOUBLE_EQ(*task.goal->yaw, 1.2);
  EXPECT_EQ(task.seed, 7);
  EXPECT_DOUBLE_EQ(task.sim.kappa, 500.0);
  EXPECT_DOUBLE_EQ((*task.goal->position)[1], 0.2);
}

TEST_F(TaskTest, IntegrateMovesQuaternionsOnTheSphereAndMatchesConfigurationJacobian) {
  const auto model = Model::Load(ParseTaskFile(Write("task.yaml", kTask)));
  Eigen::VectorXd q = model->q_start();
  q.segment<4>(6) = Eigen::Vector4d(0.9, 0.1, -0.3, 0.2).normalized();
  Eigen::MatrixXd E(model->nq(), model->nv());
  model->ConfigurationJacobian(q, E);
  const double eps = 1e-6;
  for (int j = 0; j < model->nv(); ++j) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(model->nv());
    v[j] = 1.0;
    Eigen::VectorXd q_plus(model->nq()), q_minus(model->nq());
    model->Integrate(q, v, eps, q_plus);
    model->Integrate(q, v, -eps, q_minus);
    const Eigen::VectorXd fd = (q_plus - q_minus) / (2 * eps);
    EXPECT_LT((fd - E.col(j)).norm(), 1e-8) << "column " << j;
    EXPECT_NEAR(q_plus.segment<4>(6).norm(), 1.0, 1e-12);
  }
}

TEST_F(TaskTest, IntegrateJacobiansMatchFiniteDifferences) {
  const auto model = Model::Load(ParseTaskFile(Write("task.yaml", kTask)));
  Eigen::VectorXd q = model->q_start();
  q.segment<4>(6) = Eigen::Vector4d(0.8, -0.2, 0.5, 0.1).normalized();
  Eigen::VectorXd v(model->nv());
  for (int i = 0; i < v.size(); ++i) v[i] = 0.3 * std::sin(1.0 + i);
  const double dt = 0.1, eps = 1e-6;
  Eigen::MatrixXd D_q(model->nq(), model->nq()), D_v(model->nq(), model->nv());
  model->IntegrateJacobians(q, v, dt, D_q, D_v);
  Eigen::VectorXd plus(model->nq()), minus(model->nq());
  for (int j = 0; j < model->nv(); ++j) {
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(model->nv());
    dv[j] = eps;
    model->Integrate(q, v + dv, dt, plus);
    model->Integrate(q, v - dv, dt, minus);
    EXPECT_LT(((plus - minus) / (2 * eps) - D_v.col(j)).norm(), 1e-8) << "v column " << j;
  }
  // ∂/∂q along tangent directions q ⊕ δ e_j: D_q E e_j.
  Eigen::MatrixXd E(model->nq(), model->nv()), E_inv(model->nv(), model->nq());
  model->ConfigurationJacobian(q, E);
  model->ConfigurationJacobianInverse(q, E_inv);
  EXPECT_LT((E_inv * E - Eigen::MatrixXd::Identity(model->nv(), model->nv())).norm(), 1e-12);
  Eigen::VectorXd q_plus(model->nq()), q_minus(model->nq());
  for (int j = 0; j < model->nv(); ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(model->nv());
    e[j] = 1.0;
    model->Integrate(q, e, eps, q_plus);
    model->Integrate(q, e, -eps, q_minus);
    model->Integrate(q_plus, v, dt, plus);
    model->Integrate(q_minus, v, dt, minus);
    EXPECT_LT(((plus - minus) / (2 * eps) - D_q * E.col(j)).norm(), 1e-8) << "q direction " << j;
  }
}

// The full Jacobians (checked against finite differences above) are block diagonal: each object's
// blocks are ObjectJacobians', the robot's D_q = E = E⁺ = I and D_v = dt I.
TEST_F(TaskTest, ObjectJacobiansAreTheObjectBlocksOfTheFullJacobians) {
  const auto model = Model::Load(ParseTaskFile(Write("task.yaml", kTask)));
  Eigen::VectorXd q = model->q_start();
  q.segment<4>(6) = Eigen::Vector4d(0.8, -0.2, 0.5, 0.1).normalized();
  Eigen::VectorXd v(model->nv());
  for (int i = 0; i < v.size(); ++i) v[i] = 0.3 * std::sin(1.0 + i);
  const double dt = 0.1;
  const int nq = model->nq(), nv = model->nv();
  Eigen::MatrixXd D_q(nq, nq), D_v(nq, nv), E(nq, nv), E_inv(nv, nq);
  model->IntegrateJacobians(q, v, dt, D_q, D_v);
  model->ConfigurationJacobian(q, E);
  model->ConfigurationJacobianInverse(q, E_inv);
  // Block diagonal: the object blocks, and the robot's D_q = E = E⁺ = I, D_v = dt I.
  Eigen::MatrixXd D_q_blocks = Eigen::MatrixXd::Identity(nq, nq);
  Eigen::MatrixXd D_v_blocks = Eigen::MatrixXd::Zero(nq, nv);
  Eigen::MatrixXd E_blocks = Eigen::MatrixXd::Zero(nq, nv);
  Eigen::MatrixXd E_inv_blocks = Eigen::MatrixXd::Zero(nv, nq);
  const int nr = model->nq_r();
  D_v_blocks.bottomRightCorner(nr, nr).diagonal().setConstant(dt);
  E_blocks.bottomRightCorner(nr, nr).setIdentity();
  E_inv_blocks.bottomRightCorner(nr, nr).setIdentity();
  ASSERT_EQ(model->objects().size(), 2u);
  for (const ObjectInfo& object : model->objects()) {
    ObjectJacobianBlocks blocks;
    model->ObjectJacobians(object, q, v, dt, &blocks);
    const int iq = object.q_index, iv = object.v_index, oq = object.nq, ov = object.nv;
    D_q_blocks.block(iq, iq, oq, oq) = blocks.D_q.topLeftCorner(oq, oq);
    D_v_blocks.block(iq, iv, oq, ov) = blocks.D_v.topLeftCorner(oq, ov);
    E_blocks.block(iq, iv, oq, ov) = blocks.E.topLeftCorner(oq, ov);
    E_inv_blocks.block(iv, iq, ov, oq) = blocks.E_inv.topLeftCorner(ov, oq);
  }
  EXPECT_EQ(D_q_blocks, D_q) << D_q_blocks << "\nvs\n" << D_q;
  EXPECT_EQ(D_v_blocks, D_v) << D_v_blocks << "\nvs\n" << D_v;
  EXPECT_EQ(E_blocks, E) << E_blocks << "\nvs\n" << E;
  EXPECT_EQ(E_inv_blocks, E_inv) << E_inv_blocks << "\nvs\n" << E_inv;
}

TEST_F(TaskTest, MassMatrixIsInContactplanOrdering) {
  const auto model = Model::Load(ParseTaskFile(Write("task.yaml", kTask)));
  Data data(model);
  Eigen::MatrixXd M(model->nv(), model->nv());
  data.MassMatrix(M);
  // Box translation (slide x): box mass; ball translation: ball mass; pusher slide: tip mass.
  EXPECT_NEAR(M(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(M(3, 3), 2.0, 1e-12);
  EXPECT_NEAR(M(9, 9), 0.1, 1e-12);
  // Ball rotational inertia about its centre: 2/5 m r².
  EXPECT_NEAR(M(6, 6), 0.4 * 2.0 * 0.01, 1e-12);
  EXPECT_NEAR((M - M.transpose()).norm(), 0.0, 1e-14);
}

TEST_F(TaskTest, MissingTaskFileNamesThePath) {
  try {
    ParseTaskFile((dir_ / "absent.yaml").string());
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.yaml"), std::string::npos);
  }
}

TEST_F(TaskTest, MalformedYamlReportsTheLine) {
  const std::string message = ExpectInputError("model: scene.xml\nrobot: [unclosed\n", "");
  EXPECT_NE(message.find("task.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("malformed YAML"), std::string::npos) << message;
}

TEST_F(TaskTest, BadFieldsAreNamedWithTheirLine) {
  EXPECT_NE(ExpectInputError(Replace(kTask, "h: 0.05", "h: -0.1"), "sim.h").find("task.yaml:7:"),
            std::string::npos);
  ExpectInputError(Replace(kTask, "h: 0.05", "h: 0"), "sim.h");
  ExpectInputError(Replace(kTask, "h: 0.05", "h: .nan"), "sim.h");
  ExpectInputError(Replace(kTask, "h: 0.05", "h: .inf"), "sim.h");
  ExpectInputError(Replace(kTask, "h: 0.05", "h: fast"), "sim.h");
  ExpectInputError(Replace(kTask, "[100, 50]", "[100, -5]"), "robot.stiffness[1]");
  ExpectInputError(Replace(kTask, "[100, 50]", "[100, 50, 3]"), "robot.stiffness");
  ExpectInputError(Replace(kTask, "[100, 50]", "0"), "robot.stiffness");
  ExpectInputError(Replace(kTask, "[-0.1, 0.0]", "[-0.1]"), "start.q_r");
  ExpectInputError(Replace(kTask, "[-0.1, 0.0]", "[-0.1, .nan]"), "start.q_r[1]");
  ExpectInputError(Replace(kTask, "box: [0.25, 0.0, 0.1]", "box: [0.25, 0.0]"),
                   "start.objects.box");
  ExpectInputError(Replace(kTask, "sim:", "contact:\n  detection_distance: -0.01\nsim:"),
                   "contact.detection_distance");
  ExpectInputError(Replace(kTask, "seed: 4", "sed: 4"), "sed");
  ExpectInputError(Replace(kTask, "model: scene.xml", "model: missing.xml"), "model");
}

TEST_F(TaskTest, UnknownNamesInTheModelAreRejected) {
  EXPECT_NE(ExpectInputError(Replace(kTask, "[px, py]", "[px, pz]"), "robot.joints[1]").find("pz"),
            std::string::npos);
  ExpectInputError(Replace(kTask, "[box, ball]", "[box, cube]"), "objects[1]");
  ExpectInputError(Replace(kTask, "object: box", "object: cube"), "goal.object");
  // A joint that is neither robot nor object.
  ExpectInputError(Replace(kTask, "[box, ball]", "[box]"), "robot.joints");
  // Start outside the joint range.
  ExpectInputError(Replace(kTask, "[-0.1, 0.0]", "[-3.0, 0.0]"), "start.q_r[0]");
}

// Model::Load finds these after parsing; the messages still give the line of the field in the
// task file (kTask's line numbers), or its closest enclosing field.
TEST_F(TaskTest, ErrorsFoundByTheModelNameTheLineOfTheField) {
  const auto expect_line = [&](const std::string& text, const std::string& field, int line) {
    const std::string message = ExpectInputError(text, field);
    EXPECT_NE(message.find("/task.yaml:" + std::to_string(line) + ": "), std::string::npos)
        << message;
  };
  expect_line(Replace(kTask, "[px, py]", "[px, pz]"), "robot.joints[1]", 3);
  expect_line(Replace(kTask, "[box, ball]", "[box, cube]"), "objects[1]", 5);
  expect_line(Replace(kTask, "[-0.1, 0.0]", "[-3.0, 0.0]"), "start.q_r[0]", 9);
  expect_line(Replace(kTask, "[box, ball]", "[box]"), "robot.joints", 3);
}

TEST_F(TaskTest, ErrorsInOverriddenFieldsNameTheSetOptionEvenWhenTheModelFindsThem) {
  const auto expect_set = [&](const std::string& field, const std::string& assignment,
                              const std::string& option) {
    const std::string message = ExpectInputError(kTask, field, {assignment});
    EXPECT_EQ(message.rfind("--set " + option + ": ", 0), 0u) << message;
  };
  expect_set("start.q_r[0]", "start.q_r=[-3.0, 0.0]", "start.q_r");
  expect_set("objects[1]", "objects=[box, cube]", "objects");
  expect_set("robot.joints[1]", "robot.joints=[px, pz]", "robot.joints");
  // Mappings that the override created are the override's too.
  expect_set("simm", "simm.h=0.1", "simm");
  expect_set("sim.hh", "sim.hh=0.1", "sim.hh");
  expect_set("goal.tol", "goal.tol.pos=1", "goal.tol");
}

TEST_F(TaskTest, RepeatedFieldsAreRejectedAtTheRepeat) {
  std::string message = ExpectInputError(Replace(kTask, "h: 0.05", "h: 0.05\n  h: -5"), "sim.h");
  EXPECT_NE(message.find("/task.yaml:8: "), std::string::npos) << message;
  EXPECT_NE(message.find("repeated"), std::string::npos) << message;
  ExpectInputError(Replace(kTask, "seed: 4", "seed: 4\nseed: -3"), "seed");
  ExpectInputError(
      Replace(kTask, "box: [0.25, 0.0, 0.1]", "box: [0.25, 0.0, 0.1]\n    box: [0, 0, 0]"),
      "start.objects.box");
}

// Shapes the fuzzer found or that the validation must anticipate: missing required fields,
// scalars where mappings belong, nested keys.
TEST_F(TaskTest, StructuralErrorsAreInputErrorsNotCrashes) {
  ExpectInputError("model: scene.xml\nrobot: {stiffness: 1}\nobjects: [box]\n", "robot.joints");
  ExpectInputError("model: scene.xml\nrobot: 3\nobjects: [box]\n", "robot");
  ExpectInputError("model: scene.xml\nrobot: {joints: [px, py], stiffness: 1}\n", "objects");
  ExpectInputError(Replace(kTask, "sim:\n  h: 0.05", "sim: [1, 2]"), "sim");
  ExpectInputError(Replace(kTask, "seed: 4", "? [a, b]\n: 3"), "");
  ExpectInputError(Replace(kTask, "yaw: 0.3", "yaw: [0.3]"), "goal.yaw");
  ExpectInputError(Replace(kTask, "box: [0.25, 0.0, 0.1]", "box: {x: 1}"), "start.objects.box");
  ExpectInputError("[1, 2, 3]", "");
  ExpectInputError("", "");
}

TEST_F(TaskTest, BadOverridesNameTheSetOption) {
  const std::string message = ExpectInputError(kTask, "sim.h", {"sim.h=-1"});
  EXPECT_NE(message.find("--set sim.h"), std::string::npos) << message;
  ExpectInputError(kTask, "", {"novalue"});
  ExpectInputError(kTask, "seed", {"seed=-3"});
}

// The planar contact model works in the world x-y plane: slide and hinge axes given in a rotated
// body frame (here world x, z and −y) do not make a planar object.
TEST_F(TaskTest, PlanarObjectJointsMustBeWorldAxes) {
  std::string mjcf = kMjcf;
  mjcf = Replace(mjcf, "<body name=\"box\" pos=\"0.2 0 0.05\">",
                 "<body name=\"box\" pos=\"0.2 0 0.05\" euler=\"90 0 0\">");
  Write("scene.xml", mjcf);
  const std::string message = ExpectInputError(kTask, "objects[0]");
  EXPECT_NE(message.find("world axes"), std::string::npos) << message;
}

TEST_F(TaskTest, MalformedXmlIsAnInputErrorForTheModelField) {
  Write("scene.xml", "<mujoco><worldbody><body></worldbody></mujoco>");
  const std::string message = ExpectInputError(kTask, "model");
  EXPECT_NE(message.find("scene.xml"), std::string::npos) << message;
}

}  // namespace
}  // namespace contactplan::model
