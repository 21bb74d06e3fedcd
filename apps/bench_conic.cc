#include "apps/bench_conic.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "apps/cli_common.h"
#include "contactplan/io/atomic_file.h"
#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"
#include "contactplan/io/json_eigen.h"
#include "contactplan/io/temporary_directory.h"
#include "contactplan/opt/conic_json.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/sdpa_format.h"

extern char** environ;

namespace contactplan::cli {
namespace {

using io::Clock;
using io::SecondsSince;

struct ProcessRun {
  int exit_code = -1;  // −1: could not be started or did not exit normally.
  double wall_s = 0.0;
};

// Runs `argv` (looked up on PATH) with stdout and stderr written to `output_path`.
ProcessRun RunProcess(const std::vector<std::string>& argv, const std::string& output_path) {
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, output_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  ProcessRun run;
  const auto start = Clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return run;
  int status = 0;
  if (waitpid(pid, &status, 0) == pid && WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  run.wall_s = SecondsSince(start);
  return run;
}

struct Row {
  std::string problem;
  double ours_s = NAN;
  double ours_warm_s = NAN;  // SOCPs: UpdateData + Solve on a solver set up once.
  double peer_s = NAN;
  double peer_elapsed_s = NAN;  // CSDP's own "Elapsed time" line, when its build prints one.
  std::string expected_status = "solved";
  std::string ours_status;
  std::string peer_status;
  double ours_error = NAN;  // Relative objective error against the reference (NaN: none).
  double peer_error = NAN;
};

double RelativeError(double value, double reference) {
  return std::abs(value - reference) / std::max(1.0, std::abs(reference));
}

double GeometricMeanRatio(const std::vector<Row>& rows) {
  double sum = 0.0;
  int count = 0;
  for (const Row& row : rows) {
    if (row.ours_s > 0.0 && row.peer_s > 0.0) {
      sum += std::log(row.ours_s / row.peer_s);
      ++count;
    }
  }
  return count == 0 ? NAN : std::exp(sum / count);
}

// CSDP's exit codes (CSDP 6 user guide), in SDPA's terms: CSDP's primal is SDPA's (D).
std::string CsdpStatus(int code) {
  switch (code) {
    case 0:
      return "solved";
    case 1:
      return "dual_infeasible";
    case 2:
      return "primal_infeasible";
    case 3:
      return "solved_reduced_accuracy";
    case 4:
      return "max_iterations";
    default:
      return code < 0 ? "not_run" : "failed_" + std::to_string(code);
  }
}

// The number after `label` in `text`, NaN when absent.
double NumberAfter(const std::string& text, const std::string& label) {
  const size_t at = text.find(label);
  return at == std::string::npos ? NAN : std::strtod(text.c_str() + at + label.size(), nullptr);
}

// A problem's published outcome: its optimal objective, or that it is infeasible.
struct Published {
  std::string status;  // "solved", "primal_infeasible" or "dual_infeasible".
  double objective = NAN;
};

// optimal_values.tsv: a header line, then "name<TAB>m<TAB>n<TAB>outcome" per problem, the outcome
// being the optimal objective or "primal infeasible" / "dual infeasible".
std::map<std::string, Published> PublishedValues(const std::string& dir) {
  const std::string path = dir + "/optimal_values.tsv";
  std::istringstream in(io::ReadFile(path));
  std::map<std::string, Published> values;
  std::string line;
  std::getline(in, line);
  for (int number = 2; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    std::string name, m, n, value;
    if (!(std::getline(fields, name, '\t') && std::getline(fields, m, '\t') &&
          std::getline(fields, n, '\t') && std::getline(fields, value))) {
      continue;
    }
    if (!value.empty() && value.back() == '\r') value.pop_back();
    Published published;
    if (value == "primal infeasible" || value == "dual infeasible") {
      published.status = value == "primal infeasible" ? "primal_infeasible" : "dual_infeasible";
    } else {
      if (!ParseFiniteNumber(value, &published.objective)) {
        throw io::InputError(path, "optimal_objective",
                             "a finite number, 'primal infeasible' or 'dual infeasible' for " +
                                 name + ", got '" + value + "'",
                             number);
      }
      published.status = "solved";
    }
    values[name] = published;
  }
  return values;
}

std::vector<Row> BenchSdplib(const ConicBenchOptions& options,
                             const std::map<std::string, Published>& published,
                             const std::filesystem::path& tmp, bool* peer_failed) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(options.sdplib_dir)) {
    if (entry.path().extension() == ".dat-s") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());

  std::vector<Row> rows;
  for (const auto& file : files) {
    Row row;
    row.problem = file.stem().string();
    const auto value = published.find(row.problem);
    if (value != published.end()) row.expected_status = value->second.status;

    const auto start = Clock::now();
    const opt::SdpaProblem sdpa = opt::ReadSdpaFile(file.string());
    const opt::SolveResult ours = opt::Solve(sdpa.conic);
    row.ours_s = SecondsSince(start);
    row.ours_status = opt::ToString(ours.status);

    const std::string output = (tmp / (row.problem + ".csdp.txt")).string();
    const ProcessRun csdp =
        RunProcess({options.csdp, file.string(), (tmp / (row.problem + ".sol")).string()}, output);
    if (csdp.exit_code < 0) *peer_failed = true;
    const std::string text = csdp.exit_code < 0 ? "" : io::ReadFile(output);
    row.peer_s = csdp.wall_s;
    row.peer_elapsed_s = NumberAfter(text, "Elapsed time:");
    row.peer_status = CsdpStatus(csdp.exit_code);
    const double csdp_sdpa_primal = NumberAfter(text, "Dual objective value:");

    double reference = NAN;
    if (row.problem == "hinf12") {
      reference = csdp_sdpa_primal;
    } else if (value != published.end()) {
      reference = value->second.objective;  // NaN for the infeasible problems.
    }
    if (!std::isnan(reference)) {
      row.ours_error = RelativeError(ours.primal_objective, reference);
      if (row.problem != "hinf12") row.peer_error = RelativeError(csdp_sdpa_primal, reference);
    }
    rows.push_back(row);
  }
  return rows;
}

// A CQDC step (DESIGN.md): v ∈ R²², Q = blkdiag(ε M_o, h² K_r) for a free object (6 DoF) and a
// 16-joint robot, τ from the position controller, and 20 contacts w_i = J_i v + e_i ∈ Q³ with
// e_i = (φ_i / (μ_i h), 0, 0), φ_i ∈ [0, δ]. As a conic problem: P = Q, c = −τ, A = −J, b = e.
opt::ConicProblem CqdcStep(uint32_t seed) {
  constexpr int kObjectDofs = 6, kRobotDofs = 16, kContacts = 20;
  constexpr int n = kObjectDofs + kRobotDofs;
  constexpr double h = 0.1, delta = 0.03;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  const auto random = [&](int rows, int cols) {
    return Eigen::MatrixXd::NullaryExpr(rows, cols, [&]() { return normal(rng); });
  };
  const Eigen::MatrixXd B = random(kObjectDofs, kObjectDofs);
  const Eigen::MatrixXd M_o = 0.1 * B * B.transpose() + Eigen::MatrixXd::Identity(6, 6);
  const Eigen::VectorXd K_r =
      Eigen::VectorXd::NullaryExpr(kRobotDofs, [&]() { return 20.0 + 180.0 * uniform(rng); });
  const double epsilon =
      h * h * K_r.minCoeff() /
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M_o).eigenvalues().maxCoeff();
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  Q.topLeftCorner(kObjectDofs, kObjectDofs) = epsilon * M_o;
  Q.bottomRightCorner(kRobotDofs, kRobotDofs) = (h * h * K_r).asDiagonal();
  Eigen::VectorXd tau(n);
  tau.head(kObjectDofs) = h * random(kObjectDofs, 1);
  tau.tail(kRobotDofs) = h * K_r.cwiseProduct(0.05 * random(kRobotDofs, 1));

  Eigen::MatrixXd J(3 * kContacts, n);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(3 * kContacts);
  for (int i = 0; i < kContacts; ++i) {
    const double mu = 0.3 + 0.7 * uniform(rng);
    J.middleRows(3 * i, 3) = random(3, n);
    J.row(3 * i) /= mu;
    e[3 * i] = delta * uniform(rng) / (mu * h);
  }
  opt::ConicProblem problem;
  problem.P = Eigen::MatrixXd(Q.triangularView<Eigen::Upper>()).sparseView();
  problem.c = -tau;
  problem.A = (-J).sparseView();
  problem.b = e;
  problem.cones.second_order.assign(kContacts, 3);
  return problem;
}

// A trajectory-optimization subproblem with T = 20 knots (DESIGN.md, "Local model and planning"):
// variables δu_0..δu_{T−1} ∈ R⁴ then δq_1..δq_T ∈ R³ (planar object), with
//   δq_{t+1} = A_t δq_t + B_t δu_t (δq_0 = 0)          zero cone,
//   ‖δu_t‖ ≤ ε                                        Q⁵ per knot (trust region),
//   λ̄_{t,j} + B_λ,tj δu_t ∈ Q³ for 2 contacts          motion-set friction cones,
// and cost ‖r − δq_T‖² + Σ_t ‖D_t + δu_{t+1} − δu_t‖² (r = q_goal − q̄_T, D_t = ū_{t+1} − ū_t).
opt::ConicProblem TrajoptSubproblem(uint32_t seed) {
  constexpr int T = 20, nu = 4, nq = 3, kContacts = 2;
  constexpr int n = T * (nu + nq);
  constexpr double trust_radius = 0.1;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const auto random = [&](int rows, int cols) {
    return Eigen::MatrixXd::NullaryExpr(rows, cols, [&]() { return normal(rng); });
  };
  const auto u = [](int t) { return nu * t; };                 // Column of δu_t.
  const auto q = [](int t) { return nu * T + nq * (t - 1); };  // Column of δq_t, t ≥ 1.

  std::vector<Eigen::Triplet<double>> a;
  std::vector<double> b;
  int row = 0;
  for (int t = 0; t < T; ++t) {  // δq_{t+1} − A_t δq_t − B_t δu_t = 0.
    const Eigen::MatrixXd A_t = Eigen::MatrixXd::Identity(nq, nq) + 0.05 * random(nq, nq);
    const Eigen::MatrixXd B_t = 0.1 * random(nq, nu);
    for (int i = 0; i < nq; ++i) {
      a.emplace_back(row + i, q(t + 1) + i, 1.0);
      for (int j = 0; j < nq && t > 0; ++j) a.emplace_back(row + i, q(t) + j, -A_t(i, j));
      for (int j = 0; j < nu; ++j) a.emplace_back(row + i, u(t) + j, -B_t(i, j));
      b.push_back(0.0);
    }
    row += nq;
  }
  std::vector<int> second_order;
  for (int t = 0; t < T; ++t) {  // s = (ε, δu_t).
    b.push_back(trust_radius);
    for (int j = 0; j < nu; ++j) {
      a.emplace_back(row + 1 + j, u(t) + j, -1.0);
      b.push_back(0.0);
    }
    row += nu + 1;
    second_order.push_back(nu + 1);
  }
  for (int t = 0; t < T; ++t) {  // s = λ̄ + B_λ δu_t with λ̄ strictly inside Q³.
    for (int k = 0; k < kContacts; ++k) {
      const Eigen::Vector2d lambda_t = 0.3 * random(2, 1);
      b.push_back(lambda_t.norm() + 0.1 + std::abs(normal(rng)));
      b.push_back(lambda_t[0]);
      b.push_back(lambda_t[1]);
      const Eigen::MatrixXd B_lambda = random(3, nu);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < nu; ++j) a.emplace_back(row + i, u(t) + j, -B_lambda(i, j));
      }
      row += 3;
      second_order.push_back(3);
    }
  }

  // ½xᵀPx + cᵀx = the cost up to a constant: P = 2 (E_Tᵀ E_T + Σ_t Δ_tᵀ Δ_t), with E_T selecting
  // δq_T and Δ_t x = δu_{t+1} − δu_t; c = −2 E_Tᵀ r + 2 Σ_t Δ_tᵀ D_t.
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd r = random(nq, 1);
  P.block(q(T), q(T), nq, nq) += 2.0 * Eigen::MatrixXd::Identity(nq, nq);
  c.segment(q(T), nq) -= 2.0 * r;
  for (int t = 0; t + 1 < T; ++t) {
    const Eigen::VectorXd D_t = 0.1 * random(nu, 1);
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nu, nu);
    P.block(u(t), u(t), nu, nu) += 2.0 * I;
    P.block(u(t + 1), u(t + 1), nu, nu) += 2.0 * I;
    P.block(u(t), u(t + 1), nu, nu) -= 2.0 * I;
    P.block(u(t + 1), u(t), nu, nu) -= 2.0 * I;
    c.segment(u(t + 1), nu) += 2.0 * D_t;
    c.segment(u(t), nu) -= 2.0 * D_t;
  }
  opt::ConicProblem problem;
  problem.P = Eigen::MatrixXd(P.triangularView<Eigen::Upper>()).sparseView();
  problem.c = c;
  problem.A.resize(row, n);
  problem.A.setFromTriplets(a.begin(), a.end());
  problem.b = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  problem.cones.zero = T * nq;
  problem.cones.second_order = second_order;
  return problem;
}

// Median of `run()`'s time, repeated for at least 0.2 s (5 to 2000 times).
template <typename Run>
double MedianTime(Run run) {
  std::vector<double> times;
  const auto start = Clock::now();
  while (times.size() < 5 || (times.size() < 2000 && SecondsSince(start) < 0.2)) {
    const auto t0 = Clock::now();
    run();
    times.push_back(SecondsSince(t0));
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

std::vector<Row> BenchSocp(const ConicBenchOptions& options, const std::filesystem::path& tmp,
                           bool* peer_failed) {
  std::vector<std::pair<std::string, opt::ConicProblem>> problems;
  for (uint32_t k = 0; k < 5; ++k) problems.emplace_back("cqdc_" + std::to_string(k), CqdcStep(k));
  for (uint32_t k = 0; k < 3; ++k) {
    problems.emplace_back("trajopt_" + std::to_string(k), TrajoptSubproblem(100 + k));
  }
  std::vector<std::string> argv = {
      options.python,     options.cvxopt_peer,           "--tol", "1e-8", "--repeat", "20",
      "--known-feasible", (tmp / "cvxopt.json").string()};
  for (const auto& entry : problems) {
    const std::string& name = entry.first;
    const opt::ConicProblem& problem = entry.second;
    const std::string path = (tmp / (name + ".json")).string();
    io::WriteFileAtomically(path, opt::FormatConicJson(problem));
    argv.push_back(path);
  }
  const ProcessRun cvxopt = RunProcess(argv, (tmp / "cvxopt.txt").string());
  nlohmann::json peer = nlohmann::json::object();
  if (cvxopt.exit_code == 0) {
    peer = nlohmann::json::parse(io::ReadFile((tmp / "cvxopt.json").string()));
  } else {
    *peer_failed = true;
    std::cerr << "contactplan: CVXOPT peer failed (exit " << cvxopt.exit_code << "):\n"
              << (cvxopt.exit_code < 0 ? "" : io::ReadFile((tmp / "cvxopt.txt").string()));
  }

  std::vector<Row> rows;
  for (const auto& entry : problems) {
    const std::string& name = entry.first;
    const opt::ConicProblem& problem = entry.second;
    Row row;
    row.problem = name;
    opt::SolveResult ours;
    row.ours_s = MedianTime([&]() {
      opt::ConicSolver solver;
      solver.Setup(problem, opt::SolverOptions());
      ours = solver.Solve();
    });
    opt::ConicSolver solver;
    solver.Setup(problem, opt::SolverOptions());
    row.ours_warm_s = MedianTime([&]() {
      solver.UpdateData(problem);
      solver.Solve();
    });
    row.ours_status = opt::ToString(ours.status);
    row.peer_status = "not_run";
    if (peer.contains(name)) {
      const nlohmann::json& theirs = peer.at(name);
      row.peer_status = theirs.at("status").get<std::string>();
      row.peer_s = theirs.at("time_s").get<double>();
      if (theirs.contains("primal_objective") && theirs.at("primal_objective").is_number()) {
        row.ours_error =
            RelativeError(ours.primal_objective, theirs.at("primal_objective").get<double>());
      }
    }
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json RowsToJson(const std::vector<Row>& rows) {
  nlohmann::json list = nlohmann::json::array();
  for (const Row& row : rows) {
    list.push_back({{"problem", row.problem},
                    {"ours_s", io::NumberOrNull(row.ours_s)},
                    {"ours_warm_s", io::NumberOrNull(row.ours_warm_s)},
                    {"peer_s", io::NumberOrNull(row.peer_s)},
                    {"peer_elapsed_s", io::NumberOrNull(row.peer_elapsed_s)},
                    {"ratio", io::NumberOrNull(row.ours_s / row.peer_s)},
                    {"expected_status", row.expected_status},
                    {"ours_status", row.ours_status},
                    {"peer_status", row.peer_status},
                    {"ours_error", io::NumberOrNull(row.ours_error)},
                    {"peer_error", io::NumberOrNull(row.peer_error)}});
  }
  return list;
}

std::string Format(const char* format, double value) {
  if (!std::isfinite(value)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

void PrintTable(const std::string& title, const std::string& peer, const std::vector<Row>& rows) {
  std::printf("%s\n", title.c_str());
  std::printf("%-10s %11s %11s %8s  %-18s %-24s %10s %10s\n", "problem", "ours [s]",
              (peer + " [s]").c_str(), "ratio", "ours status", (peer + " status").c_str(),
              "ours err", (peer + " err").c_str());
  for (const Row& row : rows) {
    std::printf("%-10s %11s %11s %8s  %-18s %-24s %10s %10s\n", row.problem.c_str(),
                Format("%.3e", row.ours_s).c_str(), Format("%.3e", row.peer_s).c_str(),
                Format("%.3f", row.ours_s / row.peer_s).c_str(), row.ours_status.c_str(),
                row.peer_status.c_str(), Format("%.1e", row.ours_error).c_str(),
                Format("%.1e", row.peer_error).c_str());
  }
  std::printf("geometric-mean ratio (ours / %s): %s\n\n", peer.c_str(),
              Format("%.3f", GeometricMeanRatio(rows)).c_str());
}

}  // namespace

int RunConicBench(const ConicBenchOptions& options) {
  if (!std::filesystem::is_directory(options.sdplib_dir)) {
    throw io::InputError(options.sdplib_dir, "--sdplib", "expected a directory of .dat-s files");
  }
  const auto published = PublishedValues(options.sdplib_dir);
  std::vector<Row> sdplib, socp;
  bool peer_failed = false;
  {
    const io::TemporaryDirectory tmp("contactplan_bench_conic_");
    sdplib = BenchSdplib(options, published, tmp.path(), &peer_failed);
    socp = BenchSocp(options, tmp.path(), &peer_failed);
  }

  if (options.json) {
    const nlohmann::json j = {
        {"sdplib",
         {{"peer", "csdp"},
          {"ours_time", "read + solve, in process"},
          {"peer_time", "csdp process wall time (reads, solves, writes the solution)"},
          {"error", "|objective − published| / max(1, |published|); hinf12 against CSDP"},
          {"rows", RowsToJson(sdplib)},
          {"geomean_ratio", io::NumberOrNull(GeometricMeanRatio(sdplib))}}},
        {"socp",
         {{"peer", "cvxopt"},
          {"ours_time", "median of Setup + Solve (ours_warm_s: UpdateData + Solve)"},
          {"peer_time", "median of one coneqp call (tolerance 1e-8)"},
          {"error", "|ours − cvxopt| / max(1, |cvxopt|)"},
          {"rows", RowsToJson(socp)},
          {"geomean_ratio", io::NumberOrNull(GeometricMeanRatio(socp))}}}};
    std::cout << j.dump(2) << "\n";
  } else {
    PrintTable("SDPLIB vs CSDP (ours: read + solve; csdp: process wall time)", "csdp", sdplib);
    PrintTable("CQDC / trajopt SOCPs vs CVXOPT (medians; ours: Setup + Solve)", "cvxopt", socp);
    std::printf("ours with the solver set up once (UpdateData + Solve):");
    for (const Row& row : socp) {
      std::printf(" %s %s s", row.problem.c_str(), Format("%.3e", row.ours_warm_s).c_str());
    }
    std::printf("\n");
  }
  bool ours_ok = true;
  for (const auto* rows : {&sdplib, &socp}) {
    for (const Row& row : *rows) ours_ok = ours_ok && row.ours_status == row.expected_status;
  }
  return ours_ok && !peer_failed ? 0 : 1;
}

}  // namespace contactplan::cli
