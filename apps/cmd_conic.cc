#include "apps/cmd_conic.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/bench_conic.h"
#include "apps/cli_common.h"
#include "contactplan/io/error.h"
#include "contactplan/opt/conic_json.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/sdpa_format.h"

namespace contactplan::cli {
namespace {

struct ConicArgs {
  std::string path;
  bool json = false;
  double tol = 1e-8;
  int max_iterations = opt::SolverOptions().max_iterations;
  bool verbose = false;
};

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string Scientific(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*e", digits, value);
  return buffer;
}

int RunConic(const ConicArgs& args) {
  const bool sdpa = EndsWith(args.path, ".dat-s");
  if (!sdpa && !EndsWith(args.path, ".json")) {
    throw io::InputError(args.path, "FILE",
                         "expected a .json (conic JSON) or .dat-s (SDPA sparse) file");
  }
  const opt::ConicProblem problem =
      sdpa ? opt::ReadSdpaFile(args.path).conic : opt::ReadConicJsonFile(args.path);
  opt::SolverOptions options;
  options.tol_gap_abs = options.tol_gap_rel = options.tol_feas = options.tol_infeas = args.tol;
  options.max_iterations = args.max_iterations;
  options.verbosity = args.verbose ? 1 : 0;
  const opt::SolveResult result = opt::Solve(problem, options);

  if (args.json) {
    const nlohmann::json j = {
        {"status", opt::ToString(result.status)},  {"primal_objective", result.primal_objective},
        {"dual_objective", result.dual_objective}, {"gap", result.gap},
        {"iterations", result.iterations},         {"time_s", result.solve_time_s}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "problem     " << args.path << " (" << (sdpa ? "SDPA" : "conic JSON") << ": "
              << problem.num_variables() << " variables, " << problem.num_constraints()
              << " cone rows)\n"
              << "status      " << opt::ToString(result.status) << "\n"
              << "primal      " << Scientific(result.primal_objective, 9)
              << (sdpa ? "   SDPA (P): min cᵀx s.t. Σ F_i x_i − F_0 ⪰ 0" : "   ½xᵀPx + cᵀx") << "\n"
              << "dual        " << Scientific(result.dual_objective, 9)
              << (sdpa ? "   SDPA (D): max F_0 • Y s.t. F_i • Y = c_i, Y ⪰ 0" : "   −½xᵀPx − bᵀy")
              << "\n"
              << "gap         " << Scientific(result.gap, 3) << "\n"
              << "iterations  " << result.iterations << "\n"
              << "time        " << Scientific(result.solve_time_s, 3) << " s\n";
  }
  return result.status == opt::SolveStatus::kSolved ? kExitSuccess : kExitFailure;
}

// Accepts a finite number > 0.
CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        const bool ok = end != text.c_str() && *end == '\0' && std::isfinite(value) && value > 0.0;
        return ok ? std::string() : "expected a positive number, found '" + text + "'";
      },
      "POSITIVE");
}

}  // namespace

void RegisterConicCommands(CLI::App* app, int* exit_code) {
  auto args = std::make_shared<ConicArgs>();
  CLI::App* conic = app->add_subcommand(
      "conic", "Solve a conic problem file (.json or SDPA .dat-s, see docs/conic-format.md)");
  conic->add_option("FILE", args->path, "Problem file: .json (conic JSON) or .dat-s (SDPA sparse)")
      ->required();
  conic->add_flag("--json", args->json,
                  "Print {status, primal_objective, dual_objective, gap, iterations, time_s}");
  conic->add_option("--tol", args->tol, "Gap, feasibility and infeasibility tolerance")
      ->check(Positive())
      ->capture_default_str();
  conic->add_option("--max-iter", args->max_iterations, "Interior-point iteration limit")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  conic->add_flag("--verbose", args->verbose, "One line per interior-point iteration on stderr");
  conic->callback(
      [args, exit_code]() { *exit_code = RunCommand([&]() { return RunConic(*args); }); });

  auto bench_args = std::make_shared<ConicBenchOptions>();
  CLI::App* bench = BenchCommand(app)->add_subcommand(
      "conic", "Our conic solver vs CSDP on SDPLIB and vs CVXOPT on CQDC / trajopt SOCPs");
  bench->add_flag("--json", bench_args->json, "Print one JSON object");
  bench->add_option("--sdplib", bench_args->sdplib_dir,
                    "SDPLIB directory (default: $CONTACTPLAN_SDPLIB)");
  bench->add_option("--csdp", bench_args->csdp, "CSDP executable")->capture_default_str();
  bench->add_option("--python", bench_args->python, "Python interpreter with CVXOPT")
      ->capture_default_str();
  bench->add_option("--cvxopt-peer", bench_args->cvxopt_peer, "The CVXOPT peer script")
      ->capture_default_str();
  bench->callback([bench_args, exit_code]() {
    *exit_code = RunCommand([&]() {
      ConicBenchOptions options = *bench_args;
      if (options.sdplib_dir.empty()) {
        const char* env = std::getenv("CONTACTPLAN_SDPLIB");
        if (env == nullptr || *env == '\0') {
          throw io::InputError("", "--sdplib",
                               "expected the SDPLIB directory (or set CONTACTPLAN_SDPLIB)");
        }
        options.sdplib_dir = env;
      }
      return RunConicBench(options);
    });
  });
}

}  // namespace contactplan::cli
