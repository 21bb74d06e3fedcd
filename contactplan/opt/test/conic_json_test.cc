#include "contactplan/opt/conic_json.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "contactplan/io/error.h"

namespace contactplan::opt {
namespace {

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// A hand-written file: min ½(2x₀² + 2x₀x₂ + x₂²) + x₁ s.t. x₀ + x₁ = 1, x₁ ≥ 0, ‖(x₀, x₂)‖ ≤ 3.
const std::vector<std::string> kExampleLines = {
    "{",
    "  \"P\": {\"rows\": [0, 0, 2], \"cols\": [0, 2, 2], \"values\": [2, 1, 1.0]},",
    "  \"c\": [0, 1, 0],",
    "  \"A\": {",
    "    \"rows\": [0, 0, 1, 3, 4],",
    "    \"cols\": [0, 1, 1, 0, 2],",
    "    \"values\": [1, 1, -1, -1, -1]",
    "  },",
    "  \"b\": [1, 0, 3, 0, 0],",
    "  \"cones\": {\"zero\": 1, \"nonnegative\": 1, \"second_order\": [3]}",
    "}",
};

TEST(ConicJson, HandWrittenFileGivesTheStatedProblem) {
  const ConicProblem p = ParseConicJson(JoinLines(kExampleLines), "example.json");
  Eigen::MatrixXd P_expected(3, 3);
  P_expected << 2, 0, 1,  //
      0, 0, 0,            //
      0, 0, 1;
  Eigen::MatrixXd A_expected(5, 3);
  A_expected << 1, 1, 0,  //
      0, -1, 0,           //
      0, 0, 0,            //
      -1, 0, 0,           //
      0, 0, -1;
  EXPECT_EQ(Eigen::MatrixXd(p.P), P_expected);
  EXPECT_EQ(Eigen::MatrixXd(p.A), A_expected);
  EXPECT_EQ(p.c, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(p.b, (Eigen::VectorXd(5) << 1, 0, 3, 0, 0).finished());
  EXPECT_EQ(p.cones.zero, 1);
  EXPECT_EQ(p.cones.nonnegative, 1);
  EXPECT_EQ(p.cones.second_order, std::vector<int>{3});
  EXPECT_TRUE(p.cones.rotated.empty());
  EXPECT_TRUE(p.cones.psd.empty());
}

TEST(ConicJson, MissingPMeansALinearCost) {
  const std::string text =
      "{\"c\": [1, 2], \"A\": {\"rows\": [0], \"cols\": [1], \"values\": [3]}, \"b\": [4],"
      " \"cones\": {\"nonnegative\": 1}}";
  const ConicProblem p = ParseConicJson(text, "lp.json");
  EXPECT_EQ(p.P.rows(), 2);
  EXPECT_EQ(p.P.cols(), 2);
  EXPECT_EQ(p.P.nonZeros(), 0);
  EXPECT_EQ(p.A.coeff(0, 1), 3.0);
}

ConicProblem RandomProblem(std::mt19937* rng) {
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  std::bernoulli_distribution keep(0.3);
  ConicProblem p;
  p.cones.zero = 2;
  p.cones.nonnegative = 3;
  p.cones.second_order = {3, 1};
  p.cones.rotated = {4};
  p.cones.psd = {3, 1};
  const int m = p.cones.rows();
  const int n = 7;
  p.c = Eigen::VectorXd::NullaryExpr(n, [&]() { return value(*rng); });
  p.b = Eigen::VectorXd::NullaryExpr(m, [&]() { return value(*rng) * 1e-7; });
  std::vector<Eigen::Triplet<double>> a, q;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      if (keep(*rng)) a.emplace_back(i, j, value(*rng) / 3.0);
    }
  }
  a.emplace_back(0, 0, 0.0);  // An explicit zero survives the round trip too.
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      if (keep(*rng)) q.emplace_back(i, j, value(*rng) * 1e11);
    }
  }
  p.A.resize(m, n);
  p.A.setFromTriplets(a.begin(), a.end());
  p.P.resize(n, n);
  p.P.setFromTriplets(q.begin(), q.end());
  return p;
}

TEST(ConicJson, WriteThenReadReproducesTheProblemExactly) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const ConicProblem p = RandomProblem(&rng);
    const ConicProblem q = ParseConicJson(FormatConicJson(p), "roundtrip.json");
    EXPECT_EQ(Eigen::MatrixXd(q.P), Eigen::MatrixXd(p.P));
    EXPECT_EQ(Eigen::MatrixXd(q.A), Eigen::MatrixXd(p.A));
    EXPECT_EQ(q.A.nonZeros(), p.A.nonZeros());
    EXPECT_EQ(q.c, p.c);
    EXPECT_EQ(q.b, p.b);
    EXPECT_EQ(q.cones.zero, p.cones.zero);
    EXPECT_EQ(q.cones.nonnegative, p.cones.nonnegative);
    EXPECT_EQ(q.cones.second_order, p.cones.second_order);
    EXPECT_EQ(q.cones.rotated, p.cones.rotated);
    EXPECT_EQ(q.cones.psd, p.cones.psd);
  }
}

TEST(ConicJson, ReadsFileFromDiskAndNamesAMissingFile) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("contactplan_conic_json_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "example.json").string();
  std::ofstream(path) << JoinLines(kExampleLines);
  EXPECT_EQ(ReadConicJsonFile(path).num_constraints(), 5);
  std::filesystem::remove_all(dir);
  EXPECT_THROW(ReadConicJsonFile(path), io::InputError);
}

TEST(ConicJson, WriterRejectsInconsistentProblems) {
  std::mt19937 rng(3);
  ConicProblem p = RandomProblem(&rng);
  ConicProblem wrong_cones = p;
  wrong_cones.cones.nonnegative += 1;
  EXPECT_THROW(FormatConicJson(wrong_cones), std::invalid_argument);
  ConicProblem lower = p;
  lower.P.insert(3, 1) = 1.0;
  EXPECT_THROW(FormatConicJson(lower), std::invalid_argument);
  ConicProblem nan = p;
  nan.c[2] = std::nan("");
  EXPECT_THROW(FormatConicJson(nan), std::invalid_argument);
  ConicProblem short_b = p;
  short_b.b.conservativeResize(p.b.size() - 1);
  EXPECT_THROW(FormatConicJson(short_b), std::invalid_argument);
}

struct MalformedCase {
  const char* name;
  int line_to_change;  // 1-based line of kExampleLines replaced by `replacement`.
  std::string replacement;
  std::string field;
  int line;
  std::string message_part;
};

TEST(ConicJson, MalformedInputIsAnInputErrorWithFieldPathAndLine) {
  const std::vector<MalformedCase> cases = {
      {"syntax error", 6, "    \"cols\": [0, 1, 1, 0, 2]", "", 7, "valid JSON"},
      {"truncated", 11, "", "", 11, "valid JSON"},
      {"number overflow", 3, "  \"c\": [0, 1e999, 0],", "", 3, "overflow"},
      {"row out of range", 5, "    \"rows\": [0, 0, 1, 5, 4],", "A.rows[3]", 5, "[0, 5)"},
      {"fractional column", 6, "    \"cols\": [0.5, 1, 1, 0, 2],", "A.cols[0]", 6, "integer"},
      {"negative column", 6, "    \"cols\": [0, 1, 1, 0, -2],", "A.cols[4]", 6, "[0, 3)"},
      {"string value", 7, "    \"values\": [1, 1, \"x\", -1, -1]", "A.values[2]", 7, "number"},
      {"length mismatch", 7, "    \"values\": [1, 1, -1, -1]", "A", 4, "equal length"},
      {"missing values", 7, "    \"valuez\": [1, 1, -1, -1, -1]", "A.valuez", 7, "unknown key"},
      {"duplicate entry", 6, "    \"cols\": [0, 0, 1, 0, 2],", "A.rows[1]", 5, "index 0"},
      {"lower triangle of P", 2,
       "  \"P\": {\"rows\": [0, 2, 2], \"cols\": [0, 0, 2], \"values\": [2, 1, 1.0]},", "P.rows[1]",
       2, "upper triangle"},
      {"cone rows do not add up", 10,
       "  \"cones\": {\"zero\": 1, \"nonnegative\": 2, \"second_order\": [3]}", "cones", 10,
       "m = 5"},
      {"unknown cone", 10, "  \"cones\": {\"zero\": 1, \"nonnegative\": 1, \"second-order\": [3]}",
       "cones.second-order", 10, "unknown key"},
      {"empty second-order cone", 10,
       "  \"cones\": {\"zero\": 2, \"nonnegative\": 0, \"second_order\": [3, 0]}",
       "cones.second_order[1]", 10, "≥ 1"},
      {"repeated key", 9, "  \"b\": [1, 0, 3, 0, 0], \"c\": [0, 1, 0],", "c", 9, "once"},
      {"c not an array", 3, "  \"c\": {\"x\": 1},", "c", 3, "array"},
      {"missing b (the line of the object that lacks it)", 9, "", "b", 1, "missing"},
  };
  for (const MalformedCase& c : cases) {
    std::vector<std::string> lines = kExampleLines;
    lines[c.line_to_change - 1] = c.replacement;
    if (c.line_to_change == 11) lines.pop_back();
    try {
      ParseConicJson(JoinLines(lines), "bad.json");
      ADD_FAILURE() << c.name << ": expected InputError";
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.file(), "bad.json") << c.name;
      EXPECT_EQ(e.field(), c.field) << c.name << ": " << e.what();
      EXPECT_EQ(e.line(), c.line) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos)
          << c.name << ": " << e.what();
    }
  }
}

TEST(ConicJson, ErrorsOfTheWholeDocumentNameTheLineWhereItStarts) {
  for (const auto& [text, line] : std::vector<std::pair<std::string, int>>{
           {"\n\n[1, 2]\n", 3}, {"\n  {\n  \"b\": [1]\n}\n", 2}, {"7", 1}}) {
    try {
      ParseConicJson(text, "root.json");
      ADD_FAILURE() << text << ": expected InputError";
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
  }
}

}  // namespace
}  // namespace contactplan::opt
