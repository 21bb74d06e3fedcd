// MuJoCo 2.2.2 compatibility of model::LoadMujocoModel: newer MJCF is mapped where the meaning is
// kept (implicitfast → implicit, also inside an <include>) and rejected with the file and line
// otherwise (dampratio, <size memory>). Mapped copies live in a temporary directory (TMPDIR points
// into the test's directory): paths resolve as from the original files, which are never written.
#include "contactplan/model/mjcf_compat.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "contactplan/io/atomic_file.h"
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
    fs::create_directories(dir_ / "tmp");
    if (const char* tmpdir = ::getenv("TMPDIR")) saved_tmpdir_ = tmpdir;
    ::setenv("TMPDIR", (dir_ / "tmp").c_str(), 1);
  }
  void TearDown() override {
    if (saved_tmpdir_) {
      ::setenv("TMPDIR", saved_tmpdir_->c_str(), 1);
    } else {
      ::unsetenv("TMPDIR");
    }
    fs::remove_all(dir_);
  }

  // Writes `text` to `name` (relative to the test's directory, parents created); returns its path.
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
  }

  // Expects the model at `path` to load mapped (implicitfast → implicit) with its one mesh, and
  // nothing left in the temporary area.
  void ExpectMappedWithTheMesh(const std::string& path) const {
    mjModel* m = LoadMujocoModel(path);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
    EXPECT_EQ(m->nmesh, 1);
    mj_deleteModel(m);
    ExpectNoTemporaryFiles();
  }

  // Expects nothing left in the temporary area LoadMujocoModel uses.
  void ExpectNoTemporaryFiles() const {
    EXPECT_TRUE(fs::is_empty(dir_ / "tmp"))
        << fs::directory_iterator(dir_ / "tmp")->path().string() << " left behind";
  }

  fs::path dir_;
  std::optional<std::string> saved_tmpdir_;
};

const char* kBody = R"(  <worldbody>
    <body name="b">
      <joint name="j" type="hinge" axis="0 0 1"/>
      <geom type="capsule" size="0.02" fromto="0 0 0 0.1 0 0"/>
    </body>
  </worldbody>
)";

// A tetrahedron in OBJ format.
const char* kTetObj =
    "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

// The end of a model whose one geom is the mesh tet.obj.
const std::string kTetMeshScene =
    "  <asset><mesh name=\"tet\" file=\"tet.obj\"/></asset>\n"
    "  <worldbody><geom type=\"mesh\" mesh=\"tet\"/></worldbody>\n"
    "</mujoco>\n";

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
  EXPECT_NE(io::ReadFile((dir_ / "robot.xml").string()).find("implicitfast"), std::string::npos);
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

TEST_F(MjcfCompat, DampratioAdviceLoads) {
  const std::string path = Write("dampratio.xml", std::string("<mujoco>\n") + kBody +
                                                      "  <actuator>\n"
                                                      "    <position joint=\"j\" kp=\"10\" "
                                                      "dampratio=\"1\"/>\n"
                                                      "  </actuator>\n</mujoco>\n");
  std::string advice;
  try {
    mj_deleteModel(LoadMujocoModel(path));
    FAIL() << "loaded " << path;
  } catch (const io::InputError& e) {
    const std::string message = e.what();
    const size_t begin = message.find("<general");
    ASSERT_NE(begin, std::string::npos) << message;
    advice = message.substr(begin, message.find("/>", begin) + 2 - begin);
  }
  // The advised actuator, with kp = 10 and kv = 2 filled in, on joint j.
  for (const auto& [name, value] : {std::pair<std::string, std::string>{"kp", "10"}, {"kv", "2"}})
    for (size_t at; (at = advice.find(name)) != std::string::npos;) advice.replace(at, 2, value);
  advice.insert(std::string("<general").size(), " joint=\"j\"");
  mjModel* m =
      LoadMujocoModel(Write("advice.xml", std::string("<mujoco>\n") + kBody + "  <actuator>\n    " +
                                              advice + "\n  </actuator>\n</mujoco>\n"));
  ASSERT_NE(m, nullptr) << advice;
  ASSERT_EQ(m->nu, 1);
  EXPECT_EQ(m->actuator_gaintype[0], mjGAIN_FIXED);
  EXPECT_EQ(m->actuator_biastype[0], mjBIAS_AFFINE);
  EXPECT_DOUBLE_EQ(m->actuator_gainprm[0], 10);
  EXPECT_DOUBLE_EQ(m->actuator_biasprm[1], -10);
  EXPECT_DOUBLE_EQ(m->actuator_biasprm[2], -2);
  mj_deleteModel(m);
}

TEST_F(MjcfCompat, MappedIncludeOutsideTheModelDirectoryLeavesTheUserFileUntouched) {
  const std::string opt_text =
      "<mujoco>\n  <option integrator=\"implicitfast\" timestep=\"0.004\"/>\n</mujoco>\n";
  const std::string opt = Write("common/opt.xml", opt_text);
  const std::string path =
      Write("models/scene.xml", std::string("<mujoco>\n  <include file=\"../common/opt.xml\"/>\n") +
                                    kBody + "</mujoco>\n");
  struct stat before {};
  ASSERT_EQ(::stat(opt.c_str(), &before), 0);
  mjModel* m = LoadMujocoModel(path);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.004);
  mj_deleteModel(m);
  struct stat after {};
  ASSERT_EQ(::stat(opt.c_str(), &after), 0);
  EXPECT_EQ(after.st_ino, before.st_ino);
  EXPECT_EQ(after.st_mtim.tv_sec, before.st_mtim.tv_sec);
  EXPECT_EQ(after.st_mtim.tv_nsec, before.st_mtim.tv_nsec);
  EXPECT_EQ(io::ReadFile(opt), opt_text);
  ExpectNoTemporaryFiles();
}

TEST_F(MjcfCompat, MeshdirOutsideTheModelDirectoryResolvesInAMappedFile) {
  Write("meshes/tet.obj", kTetObj);
  const std::string path = Write("models/scene.xml",
                                 "<mujoco>\n  <compiler meshdir=\"../meshes\"/>\n"
                                 "  <option integrator=\"implicitfast\"/>\n" +
                                     kTetMeshScene);
  ExpectMappedWithTheMesh(path);
}

TEST_F(MjcfCompat, MappedIncludeInASubdirectoryLoads) {
  Write("models/tet.obj", kTetObj);
  // Nested includes are relative to the main file's directory, as in MuJoCo 2.2.2.
  Write("models/inc/opt.xml",
        "<mujoco>\n  <option integrator=\"implicitfast\"/>\n"
        "  <include file=\"inc/body.xml\"/>\n</mujoco>\n");
  Write("models/inc/body.xml", std::string("<mujoco>\n") + kBody + "</mujoco>\n");
  const std::string path =
      Write("models/scene.xml", "<mujoco>\n  <include file=\"inc/opt.xml\"/>\n" + kTetMeshScene);
  mjModel* m = LoadMujocoModel(path);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  EXPECT_EQ(m->nq, 1);
  EXPECT_EQ(m->nmesh, 1);
  mj_deleteModel(m);
  ExpectNoTemporaryFiles();
}

TEST_F(MjcfCompat, SymlinkedModelFileIsMappedWithItsLinkDirectory) {
  Write("models/tet.obj", kTetObj);
  const std::string real = Write(
      "elsewhere/real.xml", "<mujoco>\n  <option integrator=\"implicitfast\"/>\n" + kTetMeshScene);
  const fs::path path = dir_ / "models" / "scene.xml";
  fs::create_symlink(real, path);
  ExpectMappedWithTheMesh(path.string());
}

TEST_F(MjcfCompat, CommentedOutConstructsAreIgnored) {
  const std::string path = Write("scene.xml", std::string("<mujoco>\n") +
                                                  "  <!-- <include file=\"old.xml\"/> -->\n"
                                                  "  <option integrator=\"implicitfast\"/>\n" +
                                                  kBody +
                                                  "  <actuator>\n"
                                                  "    <!-- <position joint=\"j\" kp=\"10\"\n"
                                                  "         dampratio=\"1\"/> -->\n"
                                                  "    <position joint=\"j\" kp=\"10\"/>\n"
                                                  "  </actuator>\n</mujoco>\n");
  mjModel* m = LoadMujocoModel(path);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  EXPECT_EQ(m->nu, 1);
  mj_deleteModel(m);
  // A comment spanning lines keeps the line of a construct after it.
  const std::string after =
      Write("after.xml", "<mujoco>\n  <!-- one\n  two -->\n" + std::string(kBody) +
                             "  <actuator>\n    <position joint=\"j\" "
                             "dampratio=\"1\"/>\n  </actuator>\n</mujoco>\n");
  ExpectRejected(after, 11, "dampratio");
}

TEST_F(MjcfCompat, MissingIncludeIsRejectedWithItsLine) {
  const std::string path =
      Write("scene.xml", std::string("<mujoco>\n  <option integrator=\"implicitfast\"/>\n") +
                             "  <include file=\"inc/missing.xml\"/>\n" + kBody + "</mujoco>\n");
  ExpectRejected(path, 3, "inc/missing.xml");
  ExpectNoTemporaryFiles();
}

}  // namespace
}  // namespace contactplan::model
