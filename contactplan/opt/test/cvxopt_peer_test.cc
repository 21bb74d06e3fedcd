// Random seeded LPs, QPs, SOCPs (with and without a quadratic cost) and small SDPs, built feasible,
// primal infeasible or dual infeasible by construction, solved by contactplan's solver and by
// CVXOPT (Debian python3-cvxopt, run in the same test through cvxopt_peer.py): the status must be
// the same and, when solved, the objectives must agree to 1e-7 relative. Infeasibility certificates
// are also checked directly against their definitions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "contactplan/io/atomic_file.h"
#include "contactplan/opt/conic_json.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/cone_checks.h"

namespace contactplan::opt {
namespace {

// Debian's interpreter: CVXOPT comes from python3-cvxopt, which other interpreters on PATH lack.
constexpr const char* kPython = "/usr/bin/python3";
constexpr int kProblemsPerCase = 8;

enum class Shape { kLp, kQp, kSocp, kSocQp, kSdp };
enum class Kind { kFeasible, kPrimalInfeasible, kDualInfeasible };

const char* ShapeName(Shape shape) {
  switch (shape) {
    case Shape::kLp:
      return "lp";
    case Shape::kQp:
      return "qp";
    case Shape::kSocp:
      return "socp";
    case Shape::kSocQp:
      return "socqp";
    case Shape::kSdp:
      return "sdp";
  }
  return "";
}

const char* KindName(Kind kind) {
  switch (kind) {
    case Kind::kFeasible:
      return "feasible";
    case Kind::kPrimalInfeasible:
      return "primal_infeasible";
    case Kind::kDualInfeasible:
      return "dual_infeasible";
  }
  return "";
}

// The status both solvers must report for a problem of this kind.
const char* ExpectedStatus(Kind kind) {
  return kind == Kind::kFeasible ? "solved" : KindName(kind);
}

class Generator {
 public:
  explicit Generator(uint32_t seed) : rng_(seed) {}

  double Normal() { return normal_(rng_); }
  double Uniform(double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(rng_);
  }
  Eigen::MatrixXd Matrix(int rows, int cols) {
    return Eigen::MatrixXd::NullaryExpr(rows, cols, [&]() { return Normal(); });
  }
  Eigen::VectorXd Vector(int size) { return Matrix(size, 1); }

  // A point in the interior of K; the zero cone's rows are 0 (a slack) or free (a dual variable).
  Eigen::VectorXd Interior(const ConeSpec& cones, bool free_zero_rows) {
    Eigen::VectorXd v(cones.rows());
    int row = 0;
    for (int i = 0; i < cones.zero; ++i) v[row++] = free_zero_rows ? Normal() : 0.0;
    for (int i = 0; i < cones.nonnegative; ++i) v[row++] = Uniform(0.1, 1.0);
    for (int k : cones.second_order) {
      const Eigen::VectorXd u = Vector(k - 1);
      v[row] = u.norm() + Uniform(0.1, 1.0);
      v.segment(row + 1, k - 1) = u;
      row += k;
    }
    for (int k : cones.rotated) {
      const Eigen::VectorXd u = Vector(k - 2);
      const double t1 = Uniform(0.5, 1.5);
      v[row] = t1;
      v[row + 1] = u.squaredNorm() / (2.0 * t1) + Uniform(0.1, 1.0);
      v.segment(row + 2, k - 2) = u;
      row += k;
    }
    for (int p : cones.psd) {
      const Eigen::MatrixXd M = Matrix(p, p);
      const Eigen::MatrixXd X = M * M.transpose() + 0.5 * Eigen::MatrixXd::Identity(p, p);
      for (int j = 0; j < p; ++j) {
        for (int i = j; i < p; ++i) v[row++] = i == j ? X(i, j) : std::sqrt(2.0) * X(i, j);
      }
    }
    return v;
  }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> normal_;
};

ConeSpec ConesFor(Shape shape) {
  ConeSpec cones;
  switch (shape) {
    case Shape::kLp:
    case Shape::kQp:
      cones.zero = 2;
      cones.nonnegative = 14;
      break;
    case Shape::kSocp:
    case Shape::kSocQp:
      cones.zero = 1;
      cones.nonnegative = 3;
      cones.second_order = {3, 4, 5};
      cones.rotated = {3, 4};
      break;
    case Shape::kSdp:
      cones.zero = 1;
      cones.nonnegative = 2;
      cones.psd = {3, 2};
      break;
  }
  return cones;
}

// Builds the problem so that its status is `kind`:
//   feasible:          b = A x₀ + s₀ with s₀ ∈ int K and c = −P x₁ − Aᵀy₀ with y₀ ∈ int K, so that
//                      both (P) and (D) are strictly feasible;
//   primal infeasible: y ∈ int K with A projected so that Aᵀy = 0 and b shifted so that bᵀy = −1;
//   dual infeasible:   (P) feasible and a direction d with P d = 0, A d = −s_d (s_d ∈ int K) and
//                      cᵀd = −1, along which the objective decreases without bound.
ConicProblem Generate(Shape shape, Kind kind, uint32_t seed) {
  Generator g(seed);
  ConicProblem problem;
  problem.cones = ConesFor(shape);
  const int m = problem.cones.rows();
  const int n = shape == Shape::kSdp ? 6 : 10;
  const bool quadratic = shape == Shape::kQp || shape == Shape::kSocQp;
  Eigen::MatrixXd A = g.Matrix(m, n);
  Eigen::MatrixXd L = quadratic ? g.Matrix(n / 2, n) : Eigen::MatrixXd::Zero(0, n);
  Eigen::VectorXd b, c;
  switch (kind) {
    case Kind::kFeasible: {
      b = A * g.Vector(n) + g.Interior(problem.cones, false);
      c = -L.transpose() * (L * g.Vector(n)) - A.transpose() * g.Interior(problem.cones, true);
      break;
    }
    case Kind::kPrimalInfeasible: {
      const Eigen::VectorXd y = g.Interior(problem.cones, true);
      A -= y * (y.transpose() * A) / y.squaredNorm();
      b = g.Vector(m);
      b -= (b.dot(y) + 1.0) / y.squaredNorm() * y;
      c = g.Vector(n);
      break;
    }
    case Kind::kDualInfeasible: {
      const Eigen::VectorXd d = g.Vector(n);
      const Eigen::VectorXd s_d = g.Interior(problem.cones, false);
      A += (-s_d - A * d) * d.transpose() / d.squaredNorm();
      L -= (L * d) * d.transpose() / d.squaredNorm();
      b = A * g.Vector(n) + g.Interior(problem.cones, false);
      c = g.Vector(n);
      c -= (c.dot(d) + 1.0) / d.squaredNorm() * d;
      break;
    }
  }
  problem.A = A.sparseView();
  problem.b = b;
  problem.c = c;
  const Eigen::MatrixXd P = L.transpose() * L;
  problem.P = Eigen::MatrixXd(P.triangularView<Eigen::Upper>()).sparseView();
  return problem;
}

struct PeerCase {
  Shape shape;
  Kind kind;
};

class CvxoptPeer : public ::testing::TestWithParam<PeerCase> {};

TEST_P(CvxoptPeer, StatusAndObjectiveAgreeWithCvxopt) {
  const PeerCase param = GetParam();
  const std::string case_name = std::string(ShapeName(param.shape)) + "_" + KindName(param.kind);
  const char* source_dir = std::getenv("CONTACTPLAN_SOURCE_DIR");
  ASSERT_NE(source_dir, nullptr) << "CONTACTPLAN_SOURCE_DIR is set by ctest";
  const auto dir = std::filesystem::temp_directory_path() /
                   ("contactplan_cvxopt_peer_" + case_name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);

  std::vector<ConicProblem> problems;
  std::vector<std::string> names;
  std::string command = std::string(kPython) + " " + source_dir +
                        "/contactplan/opt/test/cvxopt_peer.py " + (dir / "cvxopt.json").string();
  for (int k = 0; k < kProblemsPerCase; ++k) {
    const uint32_t seed = 1000u * static_cast<uint32_t>(param.shape) +
                          100u * static_cast<uint32_t>(param.kind) + static_cast<uint32_t>(k);
    problems.push_back(Generate(param.shape, param.kind, seed));
    names.push_back(case_name + "_" + std::to_string(k));
    const std::string path = (dir / (names.back() + ".json")).string();
    io::WriteFileAtomically(path, FormatConicJson(problems.back()));
    command += " " + path;
  }
  ASSERT_EQ(std::system(command.c_str()), 0) << "CVXOPT peer failed: " << command;
  const nlohmann::json peer = nlohmann::json::parse(io::ReadFile((dir / "cvxopt.json").string()));
  std::filesystem::remove_all(dir);

  for (size_t k = 0; k < problems.size(); ++k) {
    const ConicProblem& p = problems[k];
    SCOPED_TRACE(names[k]);
    const nlohmann::json& theirs = peer.at(names[k]);
    const SolveResult ours = Solve(p);
    // The construction fixes the status, so a disagreement is blamed on the right solver.
    EXPECT_EQ(theirs.at("status").get<std::string>(), ExpectedStatus(param.kind));
    EXPECT_EQ(std::string(ToString(ours.status)), theirs.at("status").get<std::string>())
        << ours.summary();

    if (ours.status == SolveStatus::kSolved && theirs.at("status") == "solved") {
      // 1e-7 relative, or CVXOPT's own primal-dual gap where it could only certify less (it is
      // run at 1e-9 and falls back to 1e-8 and 1e-7, see cvxopt_peer.py).
      const double reference = theirs.at("primal_objective").get<double>();
      const double peer_gap = std::abs(reference - theirs.at("dual_objective").get<double>());
      EXPECT_NEAR(ours.primal_objective, reference,
                  std::max(1e-7 * std::max(1.0, std::abs(reference)), peer_gap))
          << "CVXOPT dual objective " << theirs.at("dual_objective").get<double>() << " at tol "
          << theirs.at("tol").get<double>();
    } else if (ours.status == SolveStatus::kPrimalInfeasible) {
      // Aᵀy = 0, bᵀy < 0, y ∈ K*: scaled so that bᵀy = −1.
      const double bty = p.b.dot(ours.y);
      ASSERT_LT(bty, 0.0);
      const Eigen::VectorXd y = ours.y / -bty;
      const double scale = std::max(1.0, y.lpNorm<Eigen::Infinity>());
      EXPECT_LE((p.A.transpose() * y).lpNorm<Eigen::Infinity>(), 1e-6 * scale);
      EXPECT_GE(test::MinConeEigenvalue(y, p.cones), -1e-9 * scale);
    } else if (ours.status == SolveStatus::kDualInfeasible) {
      // P x = 0, A x + s = 0, s ∈ K, cᵀx < 0: scaled so that cᵀx = −1.
      const double ctx = p.c.dot(ours.x);
      ASSERT_LT(ctx, 0.0);
      const Eigen::VectorXd x = ours.x / -ctx;
      const Eigen::VectorXd s = ours.s / -ctx;
      const double scale = std::max(1.0, x.lpNorm<Eigen::Infinity>() + s.lpNorm<Eigen::Infinity>());
      const Eigen::SparseMatrix<double> P_full = p.P.selfadjointView<Eigen::Upper>();
      EXPECT_LE((P_full * x).lpNorm<Eigen::Infinity>(), 1e-6 * scale);
      EXPECT_LE((p.A * x + s).lpNorm<Eigen::Infinity>(), 1e-6 * scale);
      EXPECT_LE(s.head(p.cones.zero).lpNorm<Eigen::Infinity>(), 1e-6 * scale);
      EXPECT_GE(test::MinConeEigenvalue(s, p.cones), -1e-9 * scale);
    }
  }
}

// A planar-pushing trust-region subproblem (plan/local/trajopt.cc, 4 knots: 20 dynamics rows, 32
// bounds, 4 motion-set cones Q³ and 3 trust-region cones Q²) on which a Newton step grazed the apex
// of a Q² and the step length missed the two nearby roots of t² − ‖x‖², so that s landed in −Q
// (reported numerical_error). Dense and both sparse paths against CVXOPT (told the problem is
// feasible and bounded, as every trust-region subproblem is: CVXOPT's QP solver has no
// certificates).
TEST(CvxoptPeerFixture, TrajoptSubproblemGrazingAConeApexSolves) {
  const char* source_dir = std::getenv("CONTACTPLAN_SOURCE_DIR");
  ASSERT_NE(source_dir, nullptr) << "CONTACTPLAN_SOURCE_DIR is set by ctest";
  const std::string fixture =
      std::string(source_dir) + "/contactplan/opt/test/data/trajopt_pusher_apex.json";
  const auto dir = std::filesystem::temp_directory_path() /
                   ("contactplan_cvxopt_fixture_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string command = std::string(kPython) + " " + source_dir +
                              "/contactplan/opt/test/cvxopt_peer.py --known-feasible " +
                              (dir / "cvxopt.json").string() + " " + fixture;
  ASSERT_EQ(std::system(command.c_str()), 0) << "CVXOPT peer failed: " << command;
  const nlohmann::json peer = nlohmann::json::parse(io::ReadFile((dir / "cvxopt.json").string()));
  std::filesystem::remove_all(dir);
  const nlohmann::json& theirs = peer.at("trajopt_pusher_apex");
  ASSERT_EQ(theirs.at("status").get<std::string>(), "solved");
  const double reference = theirs.at("primal_objective").get<double>();
  const ConicProblem problem = ParseConicJson(io::ReadFile(fixture), fixture);
  for (KktMethod method : {KktMethod::kDense, KktMethod::kSparse, KktMethod::kSparseNormal}) {
    SolverOptions options;
    options.kkt_method = method;
    const SolveResult ours = Solve(problem, options);
    ASSERT_EQ(ours.status, SolveStatus::kSolved) << ours.summary();
    EXPECT_NEAR(ours.primal_objective, reference, 1e-7 * std::max(1.0, std::abs(reference)));
  }
}

std::vector<PeerCase> AllCases() {
  std::vector<PeerCase> cases;
  for (Shape shape : {Shape::kLp, Shape::kQp, Shape::kSocp, Shape::kSocQp, Shape::kSdp}) {
    for (Kind kind : {Kind::kFeasible, Kind::kPrimalInfeasible, Kind::kDualInfeasible}) {
      cases.push_back({shape, kind});
    }
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Random, CvxoptPeer, ::testing::ValuesIn(AllCases()),
                         [](const ::testing::TestParamInfo<PeerCase>& info) {
                           return std::string(ShapeName(info.param.shape)) + "_" +
                                  KindName(info.param.kind);
                         });

}  // namespace
}  // namespace contactplan::opt
