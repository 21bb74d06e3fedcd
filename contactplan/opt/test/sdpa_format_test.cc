#include "contactplan/opt/sdpa_format.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "contactplan/io/error.h"

namespace contactplan::opt {
namespace {

// A small problem exercising every feature of the format: comments, annotations, punctuation, a
// diagonal block, a 1×1 block, a 2×2 block given through both triangles, and an explicit zero.
const char* const kExample =
    "\" a comment line\n"
    "* another comment\n"
    "3 =mdim\n"
    "\n"
    "3 =nblocks\n"
    "{-2, 1, 2}\n"
    "(1.5, -2, +0.25)\n"
    "0 1 1 1 1.0\n"
    "0 3 1 2 0.5\n"
    "1 1 2 2 3.0\n"
    "1 3 2 1 -1.0\n"
    "1 3 1 2 -1.0\n"
    "2 2 1 1 4.0\n"
    "2 3 2 2 2.0\n"
    "3 3 1 1 0.0\n"
    "3 1 1 1 -7e0\n";

// The matrices of kExample written out densely, per block: F[k][b].
std::vector<std::vector<Eigen::MatrixXd>> ExampleMatrices() {
  std::vector<std::vector<Eigen::MatrixXd>> F(4);
  for (auto& blocks : F) {
    blocks = {Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(1, 1),
              Eigen::MatrixXd::Zero(2, 2)};
  }
  F[0][0](0, 0) = 1.0;
  F[0][2](0, 1) = F[0][2](1, 0) = 0.5;
  F[1][0](1, 1) = 3.0;
  F[1][2](0, 1) = F[1][2](1, 0) = -1.0;
  F[2][1](0, 0) = 4.0;
  F[2][2](1, 1) = 2.0;
  F[3][0](0, 0) = -7.0;
  return F;
}

TEST(SdpaFormat, ExampleMapsToConicRowsColumnByColumn) {
  const SdpaProblem sdpa = ParseSdpa(kExample, "example.dat-s");
  EXPECT_EQ(sdpa.block_sizes, (std::vector<int>{-2, 1, 2}));
  EXPECT_EQ(sdpa.block_rows, (std::vector<int>{0, 2, 3}));
  const ConicProblem& p = sdpa.conic;
  EXPECT_EQ(p.cones.zero, 0);
  EXPECT_EQ(p.cones.nonnegative, 3);
  EXPECT_EQ(p.cones.psd, std::vector<int>{2});
  EXPECT_TRUE(p.cones.second_order.empty());
  ASSERT_EQ(p.num_variables(), 3);
  ASSERT_EQ(p.num_constraints(), 6);
  EXPECT_EQ(p.c, Eigen::Vector3d(1.5, -2.0, 0.25));
  EXPECT_EQ(p.P.nonZeros(), 0);

  // Rows: diag block (2), 1×1 block (1), svec of the 2×2 block: (1,1), √2·(2,1), (2,2).
  const double r2 = std::sqrt(2.0);
  Eigen::MatrixXd A_expected(6, 3);
  A_expected << 0, 0, 7,  //
      -3, 0, 0,           //
      0, -4, 0,           //
      0, 0, 0,            //
      r2, 0, 0,           //
      0, -2, 0;
  Eigen::VectorXd b_expected(6);
  b_expected << -1, 0, 0, 0, -0.5 * r2, 0;
  EXPECT_TRUE(Eigen::MatrixXd(p.A).isApprox(A_expected, 1e-15)) << Eigen::MatrixXd(p.A);
  EXPECT_TRUE(p.b.isApprox(b_expected, 1e-15)) << p.b.transpose();
  // The mirrored entry (1,2)/(2,1) of F_1 is stored once, and the explicit zero not at all.
  EXPECT_EQ(p.A.nonZeros(), 5);
}

TEST(SdpaFormat, SlackUnpacksToSdpaPrimalMatrixAndDualPairsWithTraceInnerProduct) {
  const SdpaProblem sdpa = ParseSdpa(kExample, "example.dat-s");
  const auto F = ExampleMatrices();
  const Eigen::Vector3d x(0.3, -1.1, 2.0);
  const Eigen::VectorXd s = sdpa.conic.b - sdpa.conic.A * x;
  const auto X = sdpa.BlockMatrices(s);
  ASSERT_EQ(X.size(), 3u);
  for (int b = 0; b < 3; ++b) {
    Eigen::MatrixXd expected = -F[0][b];
    for (int i = 1; i <= 3; ++i) expected += x[i - 1] * F[i][b];
    EXPECT_TRUE(X[b].isApprox(expected, 1e-14)) << "block " << b << "\n" << X[b];
  }

  // For y = svec(Y): −bᵀy = F_0 • Y and (Aᵀy)_i = −F_i • Y, i.e. the conic dual is SDPA's (D).
  Eigen::VectorXd y(6);
  y << 0.7, 1.3, 0.2, 2.0, -0.4 * std::sqrt(2.0), 0.9;
  const auto Y = sdpa.BlockMatrices(y);
  EXPECT_DOUBLE_EQ(Y[2](1, 0), -0.4);
  EXPECT_DOUBLE_EQ(Y[2](0, 1), -0.4);
  const auto dot = [&](int i) {
    double sum = 0.0;
    for (int b = 0; b < 3; ++b) sum += (F[i][b].array() * Y[b].array()).sum();
    return sum;
  };
  EXPECT_NEAR(-sdpa.conic.b.dot(y), dot(0), 1e-14);
  const Eigen::VectorXd Aty = sdpa.conic.A.transpose() * y;
  for (int i = 1; i <= 3; ++i) EXPECT_NEAR(Aty[i - 1], -dot(i), 1e-14) << "F_" << i;
}

TEST(SdpaFormat, AcceptsWindowsLineEndingsAndFileWithoutFinalNewline) {
  std::string text = kExample;
  std::string crlf;
  for (char ch : text) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  crlf.pop_back();
  crlf.pop_back();
  const SdpaProblem a = ParseSdpa(kExample, "a");
  const SdpaProblem b = ParseSdpa(crlf, "b");
  EXPECT_TRUE(Eigen::MatrixXd(a.conic.A).isApprox(Eigen::MatrixXd(b.conic.A)));
  EXPECT_EQ(a.conic.b, b.conic.b);
}

TEST(SdpaFormat, ReadsFileFromDiskAndNamesAMissingFile) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("contactplan_sdpa_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "example.dat-s").string();
  std::ofstream(path) << kExample;
  const SdpaProblem sdpa = ReadSdpaFile(path);
  EXPECT_EQ(sdpa.conic.num_constraints(), 6);
  std::filesystem::remove_all(dir);
  EXPECT_THROW(ReadSdpaFile(path), io::InputError);
}

struct MalformedCase {
  const char* name;
  std::string text;
  std::string field;
  int line;
  std::string message_part;
};

// kExample's header (lines 1–7) followed by `entries`.
std::string WithEntries(const std::string& entries) {
  const std::string example = kExample;
  const size_t header_end = example.find("0 1 1 1");
  return example.substr(0, header_end) + entries;
}

TEST(SdpaFormat, MalformedInputIsAnInputErrorWithFieldAndLine) {
  const std::vector<MalformedCase> cases = {
      {"empty file", "", "m", 1, "end of file"},
      {"only comments", "\" comment\n\n", "m", 2, "end of file"},
      {"truncated after nblocks", "2\n1\n", "block_sizes", 2, "end of file"},
      {"truncated before c", "2\n1\n3\n", "c", 3, "end of file"},
      {"m not an integer", "2.5\n1\n3\n1 1\n", "m", 1, "positive integer"},
      {"m negative", "-2\n1\n3\n1 1\n", "m", 1, "positive integer"},
      {"m and nblocks on one line", "2 1\n3\n1 1\n", "m", 1, "only"},
      {"too few block sizes", "2\n2\n3\n1 1\n", "block_sizes", 3, "found 1"},
      {"zero block size", "2\n2\n3 0\n1 1\n", "block_sizes[2]", 3, "nonzero"},
      {"block size below -2^31 (its negation overflows)", "1\n1\n-9223372036854775808\n1\n",
       "block_sizes[1]", 3, "31 bits"},
      {"block size above 2^31", "1\n2\n1 2147483648\n1\n", "block_sizes[2]", 3, "31 bits"},
      {"blocks needing 2^31 rows", "1\n1\n65536\n1\n", "block_sizes[1]", 3, "2^31"},
      {"too many c entries", "2\n1\n3\n1 1 1\n", "c", 4, "found 3"},
      {"NaN in c", "2\n1\n3\n1 nan\n", "c[2]", 4, "finite"},
      {"inf in c", "2\n1\n3\n-inf 1\n", "c[1]", 4, "finite"},
      {"garbage in c", "2\n1\n3\n1 x\n", "c[2]", 4, "'x'"},
      {"truncated entry line", WithEntries("0 1 1 1 1.0\n1 3 1"), "entry", 9, "5 fields"},
      {"too many entry fields", WithEntries("0 1 1 1 1.0 2.0\n"), "entry", 8, "found 6"},
      {"matrix index too large", WithEntries("0 1 1 1 1.0\n4 1 1 1 1.0\n"), "entry.matrix", 9,
       "0..3"},
      {"block index zero", WithEntries("0 0 1 1 1.0\n"), "entry.block", 8, "1..3"},
      {"row index out of range", WithEntries("1 3 3 1 1.0\n"), "entry.i", 8, "1..2"},
      {"column index zero", WithEntries("1 3 1 0 1.0\n"), "entry.j", 8, "1..2"},
      {"off-diagonal entry in diagonal block", WithEntries("1 1 1 2 1.0\n"), "entry.j", 8,
       "diagonal"},
      {"non-symmetric", WithEntries("1 3 1 2 1.0\n2 2 1 1 1.0\n1 3 2 1 1.5\n"), "entry", 10,
       "non-symmetric"},
      {"entry given twice", WithEntries("1 3 1 2 1.0\n1 3 1 2 1.0\n"), "entry", 9, "line 8"},
      {"mirror given twice after the entry", WithEntries("1 3 1 2 1.0\n1 3 2 1 1.0\n1 3 2 1 1.0\n"),
       "entry", 10, "line 9"},
      {"NaN entry", WithEntries("1 3 1 2 NaN\n"), "entry.value", 8, "finite"},
      {"overflowing entry", WithEntries("1 3 1 2 1e999\n"), "entry.value", 8, "finite"},
      {"garbage index", WithEntries("1 3 1x 2 1.0\n"), "entry.i", 8, "'1x'"},
      {"punctuation in an entry", WithEntries("1,3,1,2,1.0\n"), "entry", 8, "found 1"},
  };
  for (const MalformedCase& c : cases) {
    try {
      ParseSdpa(c.text, "bad.dat-s");
      ADD_FAILURE() << c.name << ": expected InputError";
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.file(), "bad.dat-s") << c.name;
      EXPECT_EQ(e.field(), c.field) << c.name << ": " << e.what();
      EXPECT_EQ(e.line(), c.line) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos)
          << c.name << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("bad.dat-s:" + std::to_string(c.line) + ": ", 0), 0u)
          << c.name << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace contactplan::opt
