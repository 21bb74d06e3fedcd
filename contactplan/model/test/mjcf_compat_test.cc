// MuJoCo 2.2.2 compatibility of model::LoadMujocoModel: newer MJCF is mapped where the meaning is
// kept (implicitfast → implicit, also inside an <include>) and rejected with the file and line
// otherwise (dampratio, <size memory>).
#include "contactplan/model/mjcf_compat.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "contactplan/io/error.h"

namespace contactplan::model {
namespace {

namespace fs = std::filesystem;

class MjcfCompat : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("contactplan_mjcf_compat_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  fs::path dir_;
};

const char* kBody = R"(  <worldbody>
    <body name="b">
      <joint name="j" type="hinge" axis="0 0 1"/>
      <geom type="capsule" size="0.02" fromto="0 0 0 0.1 0 0"/>
    </body>
  </worldbody>
)";

// Expects LoadMujocoModel(path) to throw an InputError at `line` whose message names `what`.
void ExpectRejected(const std::string& path, int line, const std::string& what) {
  try {
    mjModel* m = LoadMujocoModel(path);
    mj_deleteModel(m);
    FAIL() << "loaded " << path;
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line);
    const std::string message = e.what();
    EXPECT_NE(message.find(path + ":" + std::to_string(line)), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

TEST_F(MjcfCompat, DampratioIsRejectedWithItsLine) {
  const std::string path = Write("dampratio.xml", std::string("<mujoco>\n") + kBody +
                                                      "  <actuator>\n"
                                                      "    <position joint=\"j\" kp=\"10\"\n"
                                                      "              dampratio=\"1\"/>\n"
                                                      "  </actuator>\n</mujoco>\n");
  ExpectRejected(path, 10, "dampratio");
}

TEST_F(MjcfCompat, SizeMemoryIsRejectedWithItsLine) {
  const std::string path =
      Write("memory.xml",
            std::string("<mujoco>\n  <option timestep=\"0.002\"/>\n  <size memory=\"1M\"/>\n") +
                kBody + "</mujoco>\n");
  ExpectRejected(path, 3, "memory");
}

TEST_F(MjcfCompat, ImplicitFastLoadsAsImplicit) {
  const std::string path =
      Write("fast.xml", std::string("<mujoco>\n  <option integrator=\"implicitfast\"/>\n") + kBody +
                            "</mujoco>\n");
  mjModel* m = LoadMujocoModel(path);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  EXPECT_EQ(m->nq, 1);
  mj_deleteModel(m);
}

TEST_F(MjcfCompat, IncludedImplicitFastFileLoads) {
  Write("robot.xml",
        std::string("<mujoco>\n  <option integrator=\"implicitfast\" timestep=\"0.004\"/>\n") +
            kBody + "</mujoco>\n");
  const std::string path = Write("scene.xml",
                                 "<mujoco>\n  <include file=\"robot.xml\"/>\n  <worldbody>\n"
                                 "    <geom name=\"floor\" type=\"plane\" size=\"1 1 0.1\"/>\n"
                                 "  </worldbody>\n</mujoco>\n");
  mjModel* m = LoadMujocoModel(path);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.004);
  EXPECT_EQ(m->nq, 1);
  EXPECT_EQ(m->ngeom, 2);
  mj_deleteModel(m);
  // The mapping works on a temporary mirror: the user's files are unchanged.
  std::ifstream in(dir_ / "robot.xml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("implicitfast"), std::string::npos);
}

TEST_F(MjcfCompat, DampratioInAnIncludedFileNamesThatFile) {
  const std::string robot = Write("robot.xml", std::string("<mujoco>\n") + kBody +
                                                   "  <actuator>\n    <position joint=\"j\" "
                                                   "dampratio=\"1\"/>\n  </actuator>\n</mujoco>\n");
  const std::string path =
      Write("scene.xml", "<mujoco>\n  <include file=\"robot.xml\"/>\n</mujoco>\n");
  ExpectRejected(robot, 9, "dampratio");
  try {
    mjModel* m = LoadMujocoModel(path);
    mj_deleteModel(m);
    FAIL() << "loaded " << path;
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.file(), robot);
    EXPECT_EQ(e.line(), 9);
  }
}

}  // namespace
}  // namespace contactplan::model
