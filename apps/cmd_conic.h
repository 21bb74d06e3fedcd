// apps/cmd_conic.h — the conic solver from the command line (docs/conic-format.md):
//
//   contactplan conic FILE [--json] [--tol T] [--max-iter N]
//       solves FILE (.json: the conic JSON format; .dat-s: SDPA sparse) and prints status, primal
//       and dual objective (for SDPA files those of SDPA's (P) min cᵀx s.t. Σ F_i x_i − F_0 ⪰ 0 and
//       its dual), gap, iterations and solve time; exit 0 solved, 1 not solved (infeasible,
//       iteration or time limit, numerical failure), 2 bad input. --json prints {status,
//       primal_objective, dual_objective, gap, iterations, time_s}.
//
//   contactplan bench conic [--json] [--sdplib DIR] [--csdp PATH] [--python PATH]
//       the side-by-side benchmark of apps/bench_conic.h.
#pragma once

#include <CLI/CLI.hpp>

namespace contactplan::cli {

// Registers `conic`, and `conic` under BenchCommand(app) (cli_common.h); the exit code of the
// command that runs is written to *exit_code.
void RegisterConicCommands(CLI::App* app, int* exit_code);

}  // namespace contactplan::cli
