// The unmodified MuJoCo Menagerie models load through model::LoadMujocoModel (iiwa 14 uses
// integrator="implicitfast", which MuJoCo 2.2.2 rejects and the loader maps), with the joint and
// actuator counts that an independent reading of the XML text gives. The directory comes from
// CONTACTPLAN_MENAGERIE (CI sets it); CMake registers this test only when it is set at configure
// time.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <regex>
#include <string>

#include "contactplan/io/atomic_file.h"
#include "contactplan/model/mjcf_compat.h"

namespace contactplan::model {
namespace {

namespace fs = std::filesystem;

// CONTACTPLAN_MENAGERIE as CMake resolved it (against the source directory) at configure time.
std::string MenagerieDir() { return CONTACTPLAN_MENAGERIE_DIR; }

struct Counts {
  int nq = 0, nv = 0, nu = 0, njnt = 0;
  bool implicitfast = false;
};

// Reads `file` and its includes as text: joints and actuators outside <default> sections.
void CountText(const fs::path& file, Counts* counts) {
  std::string text = io::ReadFile(file.string());
  text = std::regex_replace(text, std::regex(R"(<!--[\s\S]*?-->)"), "");
  if (text.find("implicitfast") != std::string::npos) counts->implicitfast = true;
  // <default> sections nest; drop everything from the first <default> to the last </default>.
  const size_t first = text.find("<default");
  const size_t last = text.rfind("</default>");
  if (first != std::string::npos && last != std::string::npos) {
    text.erase(first, last + std::string("</default>").size() - first);
  }
  static const std::regex kJoint(R"(<(joint|freejoint)\b([^>]*)>)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kJoint);
       it != std::sregex_iterator(); ++it) {
    const std::string attrs = (*it)[2].str();
    int nq = 1, nv = 1;
    if ((*it)[1].str() == "freejoint" || attrs.find("type=\"free\"") != std::string::npos) {
      nq = 7;
      nv = 6;
    } else if (attrs.find("type=\"ball\"") != std::string::npos) {
      nq = 4;
      nv = 3;
    }
    counts->nq += nq;
    counts->nv += nv;
    ++counts->njnt;
  }
  static const std::regex kActuatorSection(R"(<actuator>([\s\S]*?)</actuator>)");
  static const std::regex kActuator(
      R"(<(general|motor|position|velocity|intvelocity|damper|cylinder|muscle|adhesion)\b)");
  for (auto s = std::sregex_iterator(text.begin(), text.end(), kActuatorSection);
       s != std::sregex_iterator(); ++s) {
    const std::string section = (*s)[1].str();
    counts->nu += static_cast<int>(std::distance(
        std::sregex_iterator(section.begin(), section.end(), kActuator), std::sregex_iterator()));
  }
  static const std::regex kInclude(R"(<include\s+[^>]*file\s*=\s*["']([^"']+)["'])");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kInclude);
       it != std::sregex_iterator(); ++it) {
    CountText(file.parent_path() / (*it)[1].str(), counts);
  }
}

void CheckModel(const std::string& relative, int expected_joints) {
  const fs::path path = fs::path(MenagerieDir()) / relative;
  ASSERT_TRUE(fs::is_regular_file(path)) << path << " not found (CONTACTPLAN_MENAGERIE)";
  Counts counts;
  CountText(path, &counts);
  EXPECT_EQ(counts.njnt, expected_joints) << "the text of " << path << " changed";
  mjModel* m = LoadMujocoModel(path.string());
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->njnt, counts.njnt);
  EXPECT_EQ(m->nq, counts.nq);
  EXPECT_EQ(m->nv, counts.nv);
  EXPECT_EQ(m->nu, counts.nu);
  EXPECT_GT(m->nmesh, 0) << "the published meshes were loaded";
  if (counts.implicitfast) {
    EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  }
  mj_deleteModel(m);
}

TEST(Menagerie, KukaIiwa14SceneLoadsUnmodified) { CheckModel("kuka_iiwa_14/scene.xml", 7); }

// 16 hand joints and the scene's free object.
TEST(Menagerie, WonikAllegroRightSceneLoadsUnmodified) {
  CheckModel("wonik_allegro/scene_right.xml", 17);
}

}  // namespace
}  // namespace contactplan::model
