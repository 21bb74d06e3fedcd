// The SDPLIB 1.2 test set (read from the directory in CONTACTPLAN_SDPLIB; without it every case is
// reported skipped, i.e. not run). Each problem is read with ReadSdpaFile and solved, and the
// answer is checked two independent ways:
//
// 1. From the file itself, read here by a separate minimal parser (SDPLIB files are well formed):
//    with X = Σ F_i x_i − F_0 (SDPA's primal slack) and Y the dual matrix unpacked from y, the
//    DIMACS errors
//      err1 = ‖(F_i • Y − c_i)_i‖₂ / (1 + ‖c‖₂),
//      err2 = max(0, −λ_min(Y)) / (1 + ‖c‖₂),
//      err4 = max(0, −λ_min(X)) / (1 + max|F_0|)
//    (λ_min by eigendecomposition, block by block) and the relative gap
//    |cᵀx − F_0 • Y| / (1 + |cᵀx| + |F_0 • Y|) must all be ≤ 1e-7.
// 2. cᵀx must match optimal_values.tsv to 1e-6 relative or half a unit in the last printed digit,
//    whichever is looser. hinf12's published "2e-1" is known to be wrong; there the reference is
//    CSDP's answer (the Debian `csdp` binary, run by the test), within CSDP's own primal-dual gap
//    plus 1e-6·max(1, |value|) (the optimum is ≈ 0, so a purely relative bound means nothing).
//
// infp1 must end primal infeasible with Y ⪰ 0, F_i • Y = 0, F_0 • Y > 0 (so that (P) has no
// solution), and infd1 dual infeasible with Σ F_i x_i ⪰ 0, cᵀx < 0 (so that (D) has none).
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "contactplan/io/clock.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/sdpa_format.h"
#include "contactplan/opt/test/cone_checks.h"

namespace contactplan::opt {
namespace {

constexpr double kTolerance = 1e-7;

struct Entry {
  int matrix, block, i, j;  // 0-based block, i, j.
  double value;
};

// An SDPA file as read by this test: c, the block sizes and the entries of F_0 … F_m.
struct SdpData {
  std::vector<int> block_sizes;
  Eigen::VectorXd c;
  std::vector<Entry> entries;
};

SdpData ReadSdplibFile(const std::string& path) {
  std::ifstream in(path);
  std::string text, line;
  while (std::getline(in, line)) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos && (line[first] == '"' || line[first] == '*')) continue;
    for (char& ch : line) {
      if (ch == '{' || ch == '}' || ch == '(' || ch == ')' || ch == ',') ch = ' ';
    }
    text += line + "\n";
  }
  std::istringstream tokens(text);
  SdpData data;
  int m = 0, num_blocks = 0;
  tokens >> m >> num_blocks;
  data.block_sizes.resize(num_blocks);
  for (int& size : data.block_sizes) tokens >> size;
  data.c.resize(m);
  for (int i = 0; i < m; ++i) tokens >> data.c[i];
  Entry e{};
  while (tokens >> e.matrix >> e.block >> e.i >> e.j >> e.value) {
    --e.block;
    --e.i;
    --e.j;
    data.entries.push_back(e);
  }
  return data;
}

std::vector<Eigen::MatrixXd> ZeroBlocks(const SdpData& data) {
  std::vector<Eigen::MatrixXd> blocks;
  for (int size : data.block_sizes)
    blocks.push_back(Eigen::MatrixXd::Zero(std::abs(size), std::abs(size)));
  return blocks;
}

// Σ_k weight(k) F_k, block by block.
template <typename Weight>
std::vector<Eigen::MatrixXd> Combine(const SdpData& data, Weight weight) {
  std::vector<Eigen::MatrixXd> blocks = ZeroBlocks(data);
  for (const Entry& e : data.entries) {
    const double w = weight(e.matrix);
    blocks[e.block](e.i, e.j) += w * e.value;
    if (e.i != e.j) blocks[e.block](e.j, e.i) += w * e.value;
  }
  return blocks;
}

// (F_k • Y)_k for k = 0..m.
Eigen::VectorXd TraceProducts(const SdpData& data, const std::vector<Eigen::MatrixXd>& Y) {
  Eigen::VectorXd products = Eigen::VectorXd::Zero(data.c.size() + 1);
  for (const Entry& e : data.entries) {
    products[e.matrix] += (e.i == e.j ? 1.0 : 2.0) * e.value * Y[e.block](e.i, e.j);
  }
  return products;
}

// The dual matrix from the solver's y, following the documented row layout (sdpa_format.h):
// diagonal and 1×1 blocks first, then the other blocks as svec, each group in block order.
std::vector<Eigen::MatrixXd> UnpackDual(const SdpData& data, const Eigen::VectorXd& y) {
  std::vector<Eigen::MatrixXd> blocks = ZeroBlocks(data);
  int row = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int size = data.block_sizes[b];
    if (size < 0 || size == 1) {
      for (int i = 0; i < std::abs(size); ++i) blocks[b](i, i) = y[row++];
    }
  }
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int p = data.block_sizes[b];
    if (p > 1) {
      blocks[b] = test::Smat(y.segment(row, p * (p + 1) / 2), p);
      row += p * (p + 1) / 2;
    }
  }
  EXPECT_EQ(row, y.size());
  return blocks;
}

double MinEigenvalue(const std::vector<Eigen::MatrixXd>& blocks) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::MatrixXd& block : blocks) lowest = std::min(lowest, test::MinEigenvalue(block));
  return lowest;
}

double FrobeniusNorm(const std::vector<Eigen::MatrixXd>& blocks) {
  double sum = 0.0;
  for (const Eigen::MatrixXd& block : blocks) sum += block.squaredNorm();
  return std::sqrt(sum);
}

// Half a unit in the last printed digit of a value written as in optimal_values.tsv ("1.09e+02").
double HalfUnitInLastPlace(const std::string& text) {
  const size_t e = text.find_first_of("eE");
  const std::string mantissa = text.substr(0, e);
  const int exponent = e == std::string::npos ? 0 : std::stoi(text.substr(e + 1));
  const size_t point = mantissa.find('.');
  const int decimals =
      point == std::string::npos ? 0 : static_cast<int>(mantissa.size() - point - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

std::string SdplibDir() {
  const char* dir = std::getenv("CONTACTPLAN_SDPLIB");
  return dir == nullptr ? "" : dir;
}

// optimal_values.tsv: problem → published value (as text).
std::map<std::string, std::string> PublishedValues(const std::string& dir) {
  std::ifstream in(dir + "/optimal_values.tsv");
  std::map<std::string, std::string> values;
  std::string line;
  std::getline(in, line);  // Header.
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string name, m, n, value;
    std::getline(fields, name, '\t');
    std::getline(fields, m, '\t');
    std::getline(fields, n, '\t');
    std::getline(fields, value, '\t');
    values[name] = value;
  }
  return values;
}

struct CsdpAnswer {
  bool ran = false;
  double sdpa_primal = 0.0;  // CSDP's "Dual objective value" (its dual is SDPA's (P)).
  double sdpa_dual = 0.0;    // CSDP's "Primal objective value".
  std::string output;
};

CsdpAnswer RunCsdp(const std::string& problem_path) {
  CsdpAnswer answer;
  const std::string solution = (std::filesystem::temp_directory_path() /
                                ("contactplan_sdplib_csdp_" + std::to_string(::getpid()) + ".sol"))
                                   .string();
  FILE* pipe = popen(("csdp '" + problem_path + "' '" + solution + "' 2>&1").c_str(), "r");
  if (pipe == nullptr) return answer;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) answer.output.append(buffer, n);
  pclose(pipe);
  std::filesystem::remove(solution);
  const auto value_after = [&](const std::string& label, double* value) {
    const size_t at = answer.output.find(label);
    if (at == std::string::npos) return false;
    *value = std::strtod(answer.output.c_str() + at + label.size(), nullptr);
    return true;
  };
  answer.ran = value_after("Primal objective value:", &answer.sdpa_dual) &&
               value_after("Dual objective value:", &answer.sdpa_primal);
  return answer;
}

class Sdplib : public ::testing::TestWithParam<std::string> {};

TEST_P(Sdplib, SolvedAndCheckedAgainstTheFileAndThePublishedOptimum) {
  const std::string dir = SdplibDir();
  if (dir.empty()) GTEST_SKIP() << "CONTACTPLAN_SDPLIB is not set: the SDPLIB suite is not run";
  const std::string name = GetParam();
  const std::string path = dir + "/" + name + ".dat-s";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;

  const SdpaProblem sdpa = ReadSdpaFile(path);
  const io::Clock::time_point start = io::Clock::now();
  const SolveResult result = Solve(sdpa.conic);
  const double wall_s = io::SecondsSince(start);
  std::cout << name << ": " << result.summary() << " (wall " << wall_s << " s)\n";
  RecordProperty("solve_time_s", std::to_string(wall_s));

  const SdpData data = ReadSdplibFile(path);
  ASSERT_EQ(data.c.size(), sdpa.conic.num_variables());
  const double c_norm = data.c.norm();

  if (name == "infp1") {
    ASSERT_STREQ(ToString(result.status), "primal_infeasible") << result.summary();
    const auto Y = UnpackDual(data, result.y);
    const Eigen::VectorXd products = TraceProducts(data, Y);
    const double f0_y = products[0];
    ASSERT_GT(f0_y, 0.0);
    const double scale = std::max(1.0, FrobeniusNorm(Y) / f0_y);
    EXPECT_LE(products.tail(data.c.size()).lpNorm<Eigen::Infinity>() / f0_y, 1e-6 * scale);
    EXPECT_GE(MinEigenvalue(Y) / f0_y, -1e-9 * scale);
    return;
  }
  if (name == "infd1") {
    ASSERT_STREQ(ToString(result.status), "dual_infeasible") << result.summary();
    const double ctx = data.c.dot(result.x);
    ASSERT_LT(ctx, 0.0);
    const Eigen::VectorXd x = result.x / -ctx;
    const auto M = Combine(data, [&](int k) { return k == 0 ? 0.0 : x[k - 1]; });
    EXPECT_GE(MinEigenvalue(M), -1e-6 * std::max(1.0, FrobeniusNorm(M)));
    return;
  }

  ASSERT_STREQ(ToString(result.status), "solved") << result.summary();
  const auto X = Combine(data, [&](int k) { return k == 0 ? -1.0 : result.x[k - 1]; });
  const auto Y = UnpackDual(data, result.y);
  const Eigen::VectorXd products = TraceProducts(data, Y);
  double f0_max = 0.0;
  for (const Entry& e : data.entries) {
    if (e.matrix == 0) f0_max = std::max(f0_max, std::abs(e.value));
  }
  const double primal = data.c.dot(result.x);
  const double dual = products[0];
  const double err1 = (products.tail(data.c.size()) - data.c).norm() / (1.0 + c_norm);
  const double err2 = std::max(0.0, -MinEigenvalue(Y)) / (1.0 + c_norm);
  const double err4 = std::max(0.0, -MinEigenvalue(X)) / (1.0 + f0_max);
  const double gap = std::abs(primal - dual) / (1.0 + std::abs(primal) + std::abs(dual));
  EXPECT_LE(err1, kTolerance) << "dual residual F_i • Y − c_i";
  EXPECT_LE(err2, kTolerance) << "Y ⪰ 0";
  EXPECT_LE(err4, kTolerance) << "X = Σ F_i x_i − F_0 ⪰ 0";
  EXPECT_LE(gap, kTolerance) << "primal " << primal << " dual " << dual;
  EXPECT_NEAR(result.primal_objective, primal, 1e-9 * (1.0 + std::abs(primal)))
      << "reported primal objective is SDPA's cᵀx";
  EXPECT_NEAR(result.dual_objective, dual, 1e-9 * (1.0 + std::abs(dual)))
      << "reported dual objective is SDPA's F_0 • Y";

  if (name == "hinf12") {
    const CsdpAnswer csdp = RunCsdp(path);
    ASSERT_TRUE(csdp.ran) << "csdp (Debian coinor-csdp) did not run:\n" << csdp.output;
    // The optimum is near 0 and CSDP certifies it only to its own primal-dual gap (≈1e-5 here):
    // agree within that gap plus 1e-6·max(1, |value|).
    const double tolerance = std::abs(csdp.sdpa_primal - csdp.sdpa_dual) +
                             1e-6 * std::max(1.0, std::abs(csdp.sdpa_primal));
    EXPECT_NEAR(primal, csdp.sdpa_primal, tolerance)
        << "CSDP: (P) " << csdp.sdpa_primal << ", (D) " << csdp.sdpa_dual;
    return;
  }
  const auto published = PublishedValues(dir);
  ASSERT_EQ(published.count(name), 1u) << "no entry in optimal_values.tsv";
  const std::string text = published.at(name);
  const double reference = std::stod(text);
  EXPECT_NEAR(primal, reference, std::max(1e-6 * std::abs(reference), HalfUnitInLastPlace(text)))
      << "published " << text;
}

TEST(SdplibReference, HalfUnitInLastPlaceReadsThePrintedPrecision) {
  EXPECT_DOUBLE_EQ(HalfUnitInLastPlace("1.09e+02"), 0.5);
  EXPECT_DOUBLE_EQ(HalfUnitInLastPlace("2e-1"), 0.05);
  EXPECT_DOUBLE_EQ(HalfUnitInLastPlace("-9.01001e+02"), 0.0005);
  EXPECT_DOUBLE_EQ(HalfUnitInLastPlace("5.66517e-01"), 5e-7);
}

const std::vector<std::string> kProblems = {
    "arch0",  "control1", "control2", "control3", "gpp100", "hinf1", "hinf10", "hinf11", "hinf12",
    "hinf2",  "hinf3",    "hinf4",    "hinf5",    "hinf6",  "hinf7", "hinf8",  "hinf9",  "infd1",
    "infp1",  "mcp100",   "mcp124-1", "mcp124-2", "qap5",   "qap6",  "theta1", "theta2", "truss1",
    "truss2", "truss3",   "truss4",   "truss5",   "truss6", "truss7"};

INSTANTIATE_TEST_SUITE_P(All, Sdplib, ::testing::ValuesIn(kProblems),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace contactplan::opt
