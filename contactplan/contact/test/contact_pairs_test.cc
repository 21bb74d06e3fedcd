// Pair selection and friction: categories, exclusions (task names, MJCF <exclude>, contype and
// conaffinity), no robot self-pairs, robot–environment only on request, friction rules and
// overrides, unknown names rejected, planar tangents, the Allegro-class hand, and agreement with
// MuJoCo's own pipeline (every geom margin set to δ) on the pairs the contact model needs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "contactplan/contact/contact_query.h"
#include "contactplan/contact/test/test_scene.h"
#include "contactplan/io/error.h"
#include "contactplan/model/task.h"

namespace contactplan::contact {
namespace {

// A ball on a floor under a palm fixed to the world, between two fingers (each on a slide; the
// first carries a knuckle on a hinge, the second two geoms, one with contype = conaffinity = 0),
// and a second object (cube) beside it with a jointless child body, touched by a third finger. At
// the start configuration every listed pair is within δ = 0.03 (hand-computed gaps 0.001 to 0.02).
std::string FilterScene(const std::string& contact_section) {
  return R"(
<mujoco><worldbody>
  <geom name="floor" type="plane" size="2 2 0.1" friction="0.4"/>
  <body name="palm" pos="0 0 0.15"><geom name="palm" type="box" size="0.07 0.05 0.01"/></body>
  <body name="ball" pos="0 0 0.07"><freejoint/>
    <geom name="ball" type="sphere" size="0.06" friction="0.9"/></body>
  <body name="finger1" pos="-0.075 0 0.07"><joint name="f1" type="slide" axis="1 0 0"/>
    <geom name="finger1" type="sphere" size="0.01" friction="0.3"/>
    <body name="knuckle1" pos="0 0 0.045"><joint name="k1" axis="0 1 0"/>
      <geom name="knuckle1" type="sphere" size="0.01"/></body></body>
  <body name="finger2" pos="0.075 0 0.07"><joint name="f2" type="slide" axis="1 0 0"/>
    <geom name="finger2a" type="sphere" size="0.01" priority="1" friction="0.2"/>
    <geom name="finger2b" type="sphere" size="0.01" pos="0 0 -0.025" contype="0" conaffinity="0"/>
  </body>
  <body name="cube" pos="0.11 0 0.041"><freejoint/>
    <geom name="cube" type="box" size="0.04 0.04 0.04"/>
    <geom name="cube_cap" type="sphere" size="0.02" pos="0 0 0.05"/>
    <body name="cube_child" pos="0 0 0.09">
      <geom name="cube_child" type="sphere" size="0.02"/></body>
  </body>
  <body name="finger3" pos="0.14 0 0.111"><joint name="f3" type="slide" axis="0 0 1"/>
    <geom name="finger3" type="sphere" size="0.01"/></body>
</worldbody>)" +
         contact_section + "</mujoco>";
}

std::string FilterTask(const std::string& contact_extra) {
  return "robot: {joints: [f1, k1, f2, f3], stiffness: 10}\n"
         "objects: [ball, cube]\n"
         "contact: {detection_distance: 0.03" +
         contact_extra + "}\n";
}

using GeomPair = std::pair<std::string, std::string>;  // (A, B) names.

std::map<GeomPair, std::vector<const Contact*>> ByNames(const model::Model& model,
                                                        const ContactSet& set) {
  std::map<GeomPair, std::vector<const Contact*>> pairs;
  for (const Contact& c : set) {
    pairs[{mj_id2name(model.mj(), mjOBJ_GEOM, c.geom_a),
           mj_id2name(model.mj(), mjOBJ_GEOM, c.geom_b)}]
        .push_back(&c);
  }
  return pairs;
}

struct Computed {
  std::shared_ptr<const model::Model> model;
  ContactSet set;
  std::map<GeomPair, std::vector<const Contact*>> pairs;
};

Computed ComputeAtStart(const std::string& mjcf, const std::string& task) {
  Computed result;
  result.model = test::LoadScene(mjcf, task);
  const ContactQuery query(result.model);
  model::Data data(result.model);
  query.Compute(&data, &result.set);
  test::ExpectContactInvariants(query, result.set, "filter scene");
  result.pairs = ByNames(*result.model, result.set);
  return result;
}

TEST(ContactPairsTest, UnfilteredSceneHasEveryNeededCategoryAndNoSelfPairs) {
  const Computed c = ComputeAtStart(FilterScene(""), FilterTask(""));
  for (const GeomPair& expected : std::vector<GeomPair>{{"floor", "ball"},
                                                        {"palm", "ball"},
                                                        {"finger1", "ball"},
                                                        {"knuckle1", "ball"},
                                                        {"finger2a", "ball"},
                                                        {"floor", "cube"},
                                                        {"ball", "cube"},
                                                        {"finger2a", "cube"},
                                                        {"palm", "cube_child"},
                                                        {"finger3", "cube_cap"},
                                                        {"finger3", "cube_child"}}) {
    EXPECT_EQ(c.pairs.count(expected), 1u) << expected.first << "-" << expected.second;
  }
  EXPECT_EQ(c.pairs.at({"floor", "ball"})[0]->category, PairCategory::kObjectEnvironment);
  EXPECT_EQ(c.pairs.at({"finger1", "ball"})[0]->category, PairCategory::kObjectRobot);
  EXPECT_EQ(c.pairs.at({"ball", "cube"})[0]->category, PairCategory::kObjectObject);
  EXPECT_EQ(c.pairs.at({"finger3", "cube_child"})[0]->object_b, 1);  // Child of an object.
  for (const auto& [names, contacts] : c.pairs) {
    const std::string pair = names.first + "-" + names.second;
    // finger1–knuckle1 (robot self), cube–cube_cap (one body), cube–cube_child (one object),
    // palm–floor (environment), robot–environment (not requested): never.
    EXPECT_NE(contacts[0]->category, PairCategory::kRobotEnvironment) << pair;
    EXPECT_NE(names, GeomPair("finger1", "knuckle1")) << pair;
    EXPECT_TRUE(names.first.rfind("cube", 0) != 0 || names.second.rfind("cube", 0) != 0) << pair;
    // finger2b has contype = conaffinity = 0.
    EXPECT_NE(names.first, "finger2b") << pair;
  }
}

TEST(ContactPairsTest, TaskAndMujocoExclusionsAreHonored) {
  const Computed c = ComputeAtStart(
      FilterScene("<contact><exclude body1='ball' body2='finger1'/></contact>"),
      FilterTask(", exclude: [[palm, ball], [finger2a, ball], [cube_child, finger3]]"));
  EXPECT_EQ(c.pairs.count({"finger1", "ball"}), 0u) << "MJCF <exclude> body pair";
  EXPECT_EQ(c.pairs.count({"knuckle1", "ball"}), 1u) << "<exclude> names bodies, not subtrees";
  EXPECT_EQ(c.pairs.count({"palm", "ball"}), 0u) << "task exclude by body (and geom) name";
  EXPECT_EQ(c.pairs.count({"finger2a", "ball"}), 0u) << "task exclude by geom name";
  EXPECT_EQ(c.pairs.count({"finger3", "cube_child"}), 0u) << "task exclude by body name";
  EXPECT_EQ(c.pairs.count({"finger3", "cube_cap"}), 1u);
  EXPECT_EQ(c.pairs.count({"floor", "ball"}), 1u);
}

TEST(ContactPairsTest, RobotEnvironmentPairsOnlyWhenRequested) {
  const Computed off = ComputeAtStart(FilterScene(""), FilterTask(""));
  const Computed on = ComputeAtStart(FilterScene(""), FilterTask(", robot_environment: true"));
  EXPECT_EQ(off.pairs.count({"palm", "knuckle1"}), 0u);
  ASSERT_EQ(on.pairs.count({"palm", "knuckle1"}), 1u);
  EXPECT_EQ(on.pairs.at({"palm", "knuckle1"})[0]->category, PairCategory::kRobotEnvironment);
  EXPECT_EQ(on.pairs.count({"finger1", "knuckle1"}), 0u) << "robot self-pair";
  EXPECT_EQ(on.set.size(), off.set.size() + static_cast<int>(on.pairs.size() - off.pairs.size()));
}

TEST(ContactPairsTest, FrictionFollowsMujocoRuleAndTaskOverrides) {
  const Computed rule = ComputeAtStart(FilterScene(""), FilterTask(""));
  EXPECT_DOUBLE_EQ(rule.pairs.at({"floor", "ball"})[0]->mu, 0.9) << "max of 0.4 and 0.9";
  EXPECT_DOUBLE_EQ(rule.pairs.at({"finger1", "ball"})[0]->mu, 0.9) << "max of 0.3 and 0.9";
  EXPECT_DOUBLE_EQ(rule.pairs.at({"finger2a", "ball"})[0]->mu, 0.2) << "higher priority wins";
  const Computed overridden = ComputeAtStart(
      FilterScene(""),
      FilterTask(", friction: [{pair: [ball, floor], mu: 0.55}, "
                 "{pair: [finger1, ball], mu: 0.1}, {pair: [ball, finger1], mu: 0.15}]"));
  EXPECT_DOUBLE_EQ(overridden.pairs.at({"floor", "ball"})[0]->mu, 0.55);
  EXPECT_DOUBLE_EQ(overridden.pairs.at({"finger1", "ball"})[0]->mu, 0.15) << "last entry wins";
  EXPECT_DOUBLE_EQ(overridden.pairs.at({"knuckle1", "ball"})[0]->mu, 1.0)
      << "not named: max(1, 0.9)";
}

TEST(ContactPairsTest, MjcfPairBypassesContypeWithItsFriction) {
  const Computed c = ComputeAtStart(
      FilterScene("<contact><pair geom1='finger2b' geom2='ball' friction='0.35 0.35'/></contact>"),
      FilterTask(""));
  ASSERT_EQ(c.pairs.count({"finger2b", "ball"}), 1u);
  EXPECT_DOUBLE_EQ(c.pairs.at({"finger2b", "ball"})[0]->mu, 0.35);
}

TEST(ContactPairsTest, UnknownNamesAreInputErrorsNamingTheField) {
  const std::string mjcf = FilterScene("");
  const auto expect_error = [&](const std::string& extra, const std::string& field) {
    const std::string file = test::WriteScene(mjcf, FilterTask(extra));
    const auto model = model::Model::Load(model::ParseTaskFile(file));
    try {
      const ContactQuery query(model);
      ADD_FAILURE() << "no error for " << extra;
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.field(), field);
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(std::string(e.what()).find("nosuch"), std::string::npos) << e.what();
    }
  };
  expect_error(", exclude: [[ball, floor], [nosuch, ball]]", "contact.exclude[1]");
  expect_error(", friction: [{pair: [ball, nosuch], mu: 0.5}]", "contact.friction[0].pair");
}

TEST(ContactPairsTest, PlanarTaskGivesInPlaneTangentsAndFlagsTableNormals) {
  const std::string mjcf = test::PlanarPusherMjcf();
  const Computed c = ComputeAtStart(mjcf,
                                    "robot: {joints: [px, py], stiffness: 100}\nobjects: [box]\n"
                                    "contact: {detection_distance: 0.03}\nstart: {q_r: [-0.12, "
                                    "0.03], objects: {box: [0, 0, 0.2]}}\n");
  ASSERT_EQ(c.pairs.count({"pusher", "box"}), 1u);
  ASSERT_EQ(c.pairs.count({"table", "box"}), 1u);
  for (const Contact* contact : c.pairs.at({"pusher", "box"})) {
    EXPECT_TRUE(contact->in_plane);
    EXPECT_LT((contact->t1_W - Eigen::Vector3d::UnitZ().cross(contact->n_W).normalized()).norm(),
              1e-12);
    EXPECT_LT((contact->t2_W - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  }
  for (const Contact* contact : c.pairs.at({"table", "box"})) {
    EXPECT_FALSE(contact->in_plane) << "table normal is out of the plane";
  }
}

// Multiset of (sorted geom pair, rounded φ) for comparison with MuJoCo's pipeline.
using Key = std::tuple<int, int, long long>;
Key MakeKey(int g1, int g2, double dist) {
  return {std::min(g1, g2), std::max(g1, g2), std::llround(dist * 1e9)};
}

// Our contacts equal MuJoCo's (with margins δ) restricted to pairs the contact model needs, after
// the task's exclusions. Returns MuJoCo's robot–robot contact count.
int ExpectAgreementWithMujoco(const std::shared_ptr<const model::Model>& model,
                              const Eigen::VectorXd& q, const std::string& label) {
  const ContactQuery query(model);
  model::Data data(model);
  data.SetConfiguration(q);
  ContactSet set;
  query.Compute(&data, &set, false);
  test::ExpectContactInvariants(query, set, label);
  std::vector<Key> ours, reference;
  for (const Contact& c : set) ours.push_back(MakeKey(c.geom_a, c.geom_b, c.phi));
  const mjModel* m = model->mj();
  const auto names = [m](int g, const std::string& name) {
    const char* geom = mj_id2name(m, mjOBJ_GEOM, g);
    const char* body = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[g]);
    return (geom != nullptr && name == geom) || (body != nullptr && name == body);
  };
  int robot_robot = 0;
  for (const test::ReferenceContact& r : test::MujocoMarginContacts(*model, q)) {
    const int o1 = test::BodyOwner(*model, m->geom_bodyid[r.geom1]);
    const int o2 = test::BodyOwner(*model, m->geom_bodyid[r.geom2]);
    if (o1 == -1 && o2 == -1) ++robot_robot;
    if (o1 == o2 || (o1 < 0 && o2 < 0 && !model->task().contact.robot_environment)) continue;
    bool excluded = false;
    for (const auto& [x, y] : model->task().contact.exclude) {
      excluded |=
          (names(r.geom1, x) && names(r.geom2, y)) || (names(r.geom1, y) && names(r.geom2, x));
    }
    if (!excluded) reference.push_back(MakeKey(r.geom1, r.geom2, r.dist));
  }
  std::sort(ours.begin(), ours.end());
  std::sort(reference.begin(), reference.end());
  EXPECT_EQ(ours, reference) << label << ": " << ours.size() << " contacts, MuJoCo "
                             << reference.size();
  return robot_robot;
}

TEST(ContactPairsTest, AllegroClassHandHasOnlyBallContactsWhereMujocoMarginsFillTheBuffer) {
  const auto model = test::LoadScene(test::AllegroClassHandMjcf(), test::AllegroClassHandTask());
  const ContactQuery query(model);
  model::Data data(model);
  ContactSet set;
  query.Compute(&data, &set);
  const int robot_robot = ExpectAgreementWithMujoco(model, model->q_start(), "allegro-class hand");
  EXPECT_GE(robot_robot, 100) << "the scene should reproduce the finger-finger flood";
  EXPECT_GE(set.size(), 4);
  EXPECT_LE(set.size(), 30);
  for (const Contact& c : set) EXPECT_EQ(c.object_b, 0) << "every contact involves the ball";
}

TEST(ContactPairsTest, FilterSceneAgreesWithMujoco) {
  const auto model =
      test::LoadScene(FilterScene("<contact><exclude body1='ball' body2='finger1'/></contact>"),
                      FilterTask(", robot_environment: true, exclude: [[palm, ball]]"));
  ExpectAgreementWithMujoco(model, model->q_start(), "filter scene");
}

TEST(ContactPairsTest, EveryRepositoryTaskAgreesWithMujoco) {
  const std::vector<std::string> tasks = test::RepositoryTaskFiles();
  ASSERT_FALSE(tasks.empty()) << "no tasks/*.yaml under CONTACTPLAN_SOURCE_DIR";
  for (const std::string& file : tasks) {
    SCOPED_TRACE(file);
    const auto model = model::Model::Load(model::ParseTaskFile(file));
    ExpectAgreementWithMujoco(model, model->q_start(), file + " at start");
    ExpectAgreementWithMujoco(model,
                              test::PerturbedConfiguration(*model, model->q_start(), 0.02, 3),
                              file + " perturbed");
  }
}

}  // namespace
}  // namespace contactplan::contact
