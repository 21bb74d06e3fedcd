// Contact candidates against hand-computed geometry: φ, normal and witness points for sphere–plane,
// sphere–sphere, box–plane and capsule–box, with gaps (0 < φ < δ), penetrations (φ < 0), and pairs
// beyond δ absent.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "contactplan/contact/contact_query.h"
#include "contactplan/contact/test/test_scene.h"

namespace contactplan::contact {
namespace {

using Eigen::Vector3d;

constexpr double kDelta = 0.03;
constexpr double kTol = 1e-9;

// A free object `body` (geom `object_geom`), a robot `tool` on slide joints x, y, z (in the tool
// body's frame, which is rotated by `tool_euler`) carrying `tool_geom`, and an optional plane.
std::string Scene(const std::string& object_geom, const std::string& tool_geom,
                  const std::string& tool_euler, const std::string& plane) {
  return "<mujoco><compiler angle='radian'/><worldbody>" + plane +
         "<body name='object'><freejoint/>" + object_geom + "</body><body name='tool' euler='" +
         tool_euler +
         "'><joint name='tx' type='slide' axis='1 0 0'/><joint name='ty' type='slide' axis='0 1 "
         "0'/><joint name='tz' type='slide' axis='0 0 1'/>" +
         tool_geom + "</body></worldbody></mujoco>";
}

const char* kTask =
    "robot: {joints: [tx, ty, tz], stiffness: 10}\n"
    "objects: [object]\n"
    "contact: {detection_distance: 0.03}\n";

struct Fixture {
  std::shared_ptr<const model::Model> model;
  ContactQuery query;
  model::Data data;
  ContactSet contacts;

  explicit Fixture(std::shared_ptr<const model::Model> m) : model(m), query(m), data(m) {}

  // Object pose (p_WO, R_WO) and tool position (slide coordinates), then Compute.
  const ContactSet& At(const Vector3d& p_WO, const Eigen::Quaterniond& R_WO, const Vector3d& tool) {
    Eigen::VectorXd q(model->nq());
    q << p_WO, R_WO.w(), R_WO.x(), R_WO.y(), R_WO.z(), tool;
    data.SetConfiguration(q);
    query.Compute(&data, &contacts);
    return contacts;
  }
  int Geom(const char* name) const { return mj_name2id(model->mj(), mjOBJ_GEOM, name); }
};

void ExpectVectorNear(const Vector3d& actual, const Vector3d& expected, const std::string& what) {
  EXPECT_LT((actual - expected).norm(), kTol)
      << what << ": got " << actual.transpose() << ", expected " << expected.transpose();
}

TEST(ContactGeometryTest, SphereOnTiltedPlaneMatchesProjection) {
  const double alpha = 0.3;  // Plane rotated about x: normal (0, −sin α, cos α).
  Fixture f(test::LoadScene(Scene("<geom name='ball' type='sphere' size='0.1'/>",
                                  "<geom type='sphere' size='0.01' pos='5 0 0'/>", "0 0 0",
                                  "<geom name='floor' type='plane' size='2 2 0.1' euler='" +
                                      std::to_string(alpha) + " 0 0'/>"),
                            kTask));
  const Vector3d n_plane(0.0, -std::sin(alpha), std::cos(alpha));
  const Vector3d in_plane(0.3, 0.1 * std::cos(alpha), 0.1 * std::sin(alpha));
  for (const double phi : {0.02, 0.0, -0.005}) {
    const Vector3d center = in_plane + (0.1 + phi) * n_plane;
    const ContactSet& set = f.At(center, Eigen::Quaterniond::Identity(), Vector3d::Zero());
    ASSERT_EQ(set.size(), 1) << "phi = " << phi;
    const Contact& c = set[0];
    EXPECT_EQ(c.geom_a, f.Geom("floor"));
    EXPECT_EQ(c.geom_b, f.Geom("ball"));
    EXPECT_EQ(c.category, PairCategory::kObjectEnvironment);
    EXPECT_NEAR(c.phi, phi, kTol);
    ExpectVectorNear(c.n_W, n_plane, "normal");
    ExpectVectorNear(c.p_WA, in_plane, "p_WA");
    ExpectVectorNear(c.p_WB, center - 0.1 * n_plane, "p_WB");
  }
  for (const double phi : {kDelta + 1e-4, 0.05}) {
    EXPECT_EQ(
        f.At(in_plane + (0.1 + phi) * n_plane, Eigen::Quaterniond::Identity(), Vector3d::Zero())
            .size(),
        0)
        << "phi = " << phi << " is beyond delta";
  }
}

TEST(ContactGeometryTest, SphereSphereAlongCenterLine) {
  Fixture f(test::LoadScene(Scene("<geom name='ball' type='sphere' size='0.1'/>",
                                  "<geom name='finger' type='sphere' size='0.05'/>", "0 0 0", ""),
                            kTask));
  const Vector3d c_ball(0.1, -0.2, 0.3);
  const Vector3d u = Vector3d(1.0, 2.0, -0.5).normalized();  // From the ball to the finger.
  for (const double phi : {0.025, 0.001, -0.01}) {
    const Vector3d c_finger = c_ball + (0.15 + phi) * u;
    const ContactSet& set = f.At(c_ball, Eigen::Quaterniond::Identity(), c_finger);
    ASSERT_EQ(set.size(), 1) << "phi = " << phi;
    const Contact& c = set[0];
    EXPECT_EQ(c.geom_a, f.Geom("finger"));
    EXPECT_EQ(c.geom_b, f.Geom("ball"));
    EXPECT_EQ(c.category, PairCategory::kObjectRobot);
    EXPECT_EQ(c.object_a, -1);
    EXPECT_EQ(c.object_b, 0);
    EXPECT_NEAR(c.phi, phi, kTol);
    ExpectVectorNear(c.n_W, -u, "normal (finger to ball)");
    ExpectVectorNear(c.p_WA, c_finger - 0.05 * u, "p_WA");
    ExpectVectorNear(c.p_WB, c_ball + 0.1 * u, "p_WB");
  }
  EXPECT_EQ(f.At(c_ball, Eigen::Quaterniond::Identity(), c_ball + 0.19 * u).size(), 0);
}

TEST(ContactGeometryTest, SphereOnRobotBoxKeepsNormalFromAToB) {
  // A is the robot's box (geom type 6), B the object's sphere (type 2): MuJoCo's functions take the
  // sphere first, so the pair is swapped for the narrow phase and the normal flipped back.
  Fixture f(
      test::LoadScene(Scene("<geom name='ball' type='sphere' size='0.05'/>",
                            "<geom name='plate' type='box' size='0.1 0.1 0.02'/>", "0 0 0", ""),
                      kTask));
  for (const double phi : {0.015, -0.003}) {
    const Vector3d center(0.03, -0.01, 0.02 + 0.05 + phi);
    const ContactSet& set = f.At(center, Eigen::Quaterniond::Identity(), Vector3d::Zero());
    ASSERT_EQ(set.size(), 1) << "phi = " << phi;
    const Contact& c = set[0];
    EXPECT_EQ(c.geom_a, f.Geom("plate"));
    EXPECT_EQ(c.geom_b, f.Geom("ball"));
    EXPECT_NEAR(c.phi, phi, kTol);
    ExpectVectorNear(c.n_W, Vector3d::UnitZ(), "normal (plate to ball)");
    ExpectVectorNear(c.p_WA, Vector3d(0.03, -0.01, 0.02), "p_WA");
    ExpectVectorNear(c.p_WB, Vector3d(0.03, -0.01, 0.02 + phi), "p_WB");
  }
}

TEST(ContactGeometryTest, TiltedBoxOnPlaneReportsCornersWithinDelta) {
  const Vector3d half(0.1, 0.2, 0.05);
  Fixture f(test::LoadScene(Scene("<geom name='box' type='box' size='0.1 0.2 0.05'/>",
                                  "<geom type='sphere' size='0.01' pos='5 0 0'/>", "0 0 0",
                                  "<geom name='floor' type='plane' size='2 2 0.1'/>"),
                            kTask));
  // Rotation θ about y lowers the corners at x = +a: z = h ∓ a sin θ − c cos θ.
  for (const double theta : {0.1, 0.25}) {
    const Eigen::Quaterniond R_WO(Eigen::AngleAxisd(theta, Vector3d::UnitY()));
    const double phi_low = -0.004;
    const Vector3d p_WO(0.2, -0.1,
                        phi_low + half.x() * std::sin(theta) + half.z() * std::cos(theta));
    std::vector<Vector3d> expected;  // Corners below δ.
    for (int i = 0; i < 8; ++i) {
      const Vector3d corner(i & 1 ? half.x() : -half.x(), i & 2 ? half.y() : -half.y(),
                            i & 4 ? half.z() : -half.z());
      const Vector3d p_WC = p_WO + R_WO * corner;
      if (p_WC.z() < kDelta) expected.push_back(p_WC);
    }
    ASSERT_EQ(expected.size(), theta < 0.2 ? 4u : 2u);  // The hand computation itself.
    const ContactSet& set = f.At(p_WO, R_WO, Vector3d::Zero());
    ASSERT_EQ(set.size(), static_cast<int>(expected.size())) << "theta = " << theta;
    for (const Contact& c : set) {
      EXPECT_EQ(c.geom_a, f.Geom("floor"));
      EXPECT_EQ(c.geom_b, f.Geom("box"));
      ExpectVectorNear(c.n_W, Vector3d::UnitZ(), "normal");
      double nearest = 1e9;
      Vector3d corner;
      for (const Vector3d& p : expected) {
        if ((p - c.p_WB).norm() < nearest) nearest = (p - c.p_WB).norm(), corner = p;
      }
      EXPECT_LT(nearest, kTol) << "p_WB " << c.p_WB.transpose() << " is not a box corner";
      EXPECT_NEAR(c.phi, corner.z(), kTol);
      ExpectVectorNear(c.p_WA, Vector3d(corner.x(), corner.y(), 0.0), "p_WA");
    }
  }
}

// Box yawed by ψ about z; the tool frame is yawed the same, so tool coordinates are box
// coordinates.
class CapsuleBoxTest : public ::testing::Test {
 protected:
  static constexpr double kYaw = 0.4;
  static constexpr double kRadius = 0.02;
  const Vector3d half_{0.2, 0.15, 0.05};
  const Eigen::Quaterniond R_WO_{Eigen::AngleAxisd(kYaw, Vector3d::UnitZ())};
  const Vector3d p_WO_{0.1, 0.05, 0.3};

  std::unique_ptr<Fixture> Load(const std::string& capsule_euler) {
    return std::make_unique<Fixture>(test::LoadScene(
        Scene("<geom name='box' type='box' size='0.2 0.15 0.05'/>",
              "<geom name='capsule' type='capsule' size='0.02 0.1' euler='" + capsule_euler + "'/>",
              "0 0 " + std::to_string(kYaw), ""),
        kTask));
  }
  // Tool slide coordinates (along the tool frame's axes, which are the box's) that put the tool
  // origin at box-frame point p_OT.
  Vector3d Tool(const Vector3d& p_OT) const { return R_WO_.inverse() * p_WO_ + p_OT; }
};

TEST_F(CapsuleBoxTest, ParallelCapsuleTouchesFaceAtBothEnds) {
  auto f = Load("0 1.5707963267948966 0");  // Capsule axis along the tool (= box) x axis.
  for (const double phi : {0.012, -0.004}) {
    const Vector3d p_OT(0.03, -0.02, half_.z() + kRadius + phi);
    const ContactSet& set = f->At(p_WO_, R_WO_, Tool(p_OT));
    ASSERT_EQ(set.size(), 2) << "phi = " << phi;
    std::vector<double> ends;
    for (const Contact& c : set) {
      EXPECT_EQ(c.geom_a, f->Geom("capsule"));
      EXPECT_EQ(c.geom_b, f->Geom("box"));
      EXPECT_NEAR(c.phi, phi, kTol);
      ExpectVectorNear(c.n_W, -Vector3d::UnitZ(), "normal (capsule to box)");
      const Vector3d p_OB = R_WO_.inverse() * (c.p_WB - p_WO_);
      EXPECT_NEAR(p_OB.z(), half_.z(), kTol);
      EXPECT_NEAR(p_OB.y(), p_OT.y(), kTol);
      ends.push_back(p_OB.x());
      ExpectVectorNear(c.p_WA, c.p_WB + phi * Vector3d::UnitZ(), "p_WA (above p_WB by phi)");
    }
    std::sort(ends.begin(), ends.end());
    EXPECT_NEAR(ends[0], p_OT.x() - 0.1, kTol);
    EXPECT_NEAR(ends[1], p_OT.x() + 0.1, kTol);
  }
  EXPECT_EQ(f->At(p_WO_, R_WO_, Tool(Vector3d(0.03, -0.02, half_.z() + kRadius + 0.031))).size(),
            0);
}

TEST_F(CapsuleBoxTest, CapsuleAcrossTopEdgeMatchesEdgeDistance) {
  auto f = Load("1.5707963267948966 0 0");  // Capsule axis along the tool (= box) y axis.
  for (const auto& [dx, dz] : std::vector<std::pair<double, double>>{{0.02, 0.02}, {0.01, 0.015}}) {
    const Vector3d p_OT(half_.x() + dx, 0.0, half_.z() + dz);
    const double phi = std::hypot(dx, dz) - kRadius;
    const Vector3d n_O = -Vector3d(dx, 0.0, dz).normalized();
    const ContactSet& set = f->At(p_WO_, R_WO_, Tool(p_OT));
    ASSERT_GE(set.size(), 1) << "dx = " << dx << ", dz = " << dz;
    for (const Contact& c : set) {
      EXPECT_NEAR(c.phi, phi, kTol);
      ExpectVectorNear(c.n_W, R_WO_ * n_O, "normal (capsule to box)");
      // p_WB on the box's top edge at x = a; p_WA on the capsule's surface.
      const Vector3d p_OB = R_WO_.inverse() * (c.p_WB - p_WO_);
      EXPECT_NEAR(p_OB.x(), half_.x(), kTol);
      EXPECT_NEAR(p_OB.z(), half_.z(), kTol);
      EXPECT_LE(std::abs(p_OB.y()), 0.1 + kTol);
      const Vector3d p_OA = R_WO_.inverse() * (c.p_WA - p_WO_);
      EXPECT_NEAR(std::hypot(p_OA.x() - p_OT.x(), p_OA.z() - p_OT.z()), kRadius, kTol);
    }
  }
}

}  // namespace
}  // namespace contactplan::contact
