// `contactplan view RESULT.json -o plan.html`: a version-2 result gives one self-contained page
// (the result inlined, no external resources); bad input exits 2 with the reason — a result of
// another version, a truncated file, a geom naming a mesh the scene lacks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "apps/test/cli_runner.h"

namespace {

namespace fs = std::filesystem;
using contactplan::cli::test::RunCli;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

size_t Count(const std::string& text, const std::string& needle) {
  size_t count = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) {
    ++count;
  }
  return count;
}

class CliViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = contactplan::cli::test::MakeTestDirectory("contactplan_cli_view_test");
    const std::string task = contactplan::cli::test::SourceDir() + "/tasks/planar_pusher_box.yaml";
    // A short trajopt run: exit 0 or 1 (MuJoCo's verdict), a result either way.
    const auto run = RunCli("plan " + task + " --planner trajopt --set planner.iterations=3 " +
                            "--no-html --no-plots --out " + dir_.string());
    ASSERT_LE(run.exit_code, 1) << run.output;
    std::ifstream in(dir_ / "result.json");
    result_ = nlohmann::json::parse(in);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes `result` as bad.json and runs `view` on it.
  contactplan::cli::test::CliRun View(const std::string& text) {
    std::ofstream(dir_ / "bad.json") << text;
    return RunCli("view " + (dir_ / "bad.json").string() + " -o " + (dir_ / "bad.html").string());
  }

  fs::path dir_;
  nlohmann::json result_;
};

TEST_F(CliViewTest, VersionTwoResultGivesOneSelfContainedPage) {
  result_["task"] = "</script><script>alert(1)</script>";  // Must stay inside the JSON element.
  std::ofstream(dir_ / "result.json") << result_.dump();
  const auto run =
      RunCli("view " + (dir_ / "result.json").string() + " -o " + (dir_ / "page.html").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string page = ReadText(dir_ / "page.html");
  EXPECT_EQ(Count(page, "<script"), 2u);  // The JSON element and the bundle.
  EXPECT_EQ(Count(page, "</script>"), 2u);
  EXPECT_EQ(Count(page, "src="), 0u);
  EXPECT_EQ(Count(page, "<link"), 0u);
  EXPECT_GT(page.size(), 100000u) << "no embedded bundle";
  // The inlined JSON parses back to the result.
  const size_t begin = page.find('>', page.find("id=\"contactplan-result\"")) + 1;
  const size_t end = page.find("</script>", begin);
  EXPECT_EQ(nlohmann::json::parse(page.substr(begin, end - begin)), result_);
}

TEST_F(CliViewTest, ResultOfAnotherVersionIsBadInput) {
  result_["version"] = 1;
  const auto run = View(result_.dump());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("version"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad.html"));
}

TEST_F(CliViewTest, WronglyTypedFormatOrTaskIsBadInputNamingTheField) {
  for (const char* field : {"format", "task"}) {
    nlohmann::json result = result_;
    result[field] = 5;
    const auto run = View(result.dump());
    EXPECT_EQ(run.exit_code, 2) << field << ": " << run.output;
    EXPECT_NE(run.output.find(std::string("field '") + field + "'"), std::string::npos)
        << run.output;
    EXPECT_FALSE(fs::exists(dir_ / "bad.html"));
  }
}

TEST_F(CliViewTest, TruncatedResultIsBadInput) {
  const std::string text = result_.dump();
  const auto run = View(text.substr(0, text.size() / 2));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("json"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad.html"));
}

TEST_F(CliViewTest, GeomNamingAMissingMeshIsBadInput) {
  ASSERT_TRUE(result_["scene"]["meshes"].empty());
  result_["scene"]["geoms"][0]["type"] = "mesh";
  result_["scene"]["geoms"][0]["mesh"] = 0;
  const auto run = View(result_.dump());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("scene.geoms[0].mesh"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad.html"));
}

TEST_F(CliViewTest, MissingResultFileIsBadInput) {
  const auto run = RunCli("view " + (dir_ / "none.json").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

}  // namespace
