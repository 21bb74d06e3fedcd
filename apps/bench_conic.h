// apps/bench_conic.h — `contactplan bench conic`: contactplan's conic solver side by side with its
// peers, in one run on one machine.
//
//   SDPLIB vs CSDP: every .dat-s file of the SDPLIB directory is read and solved by us (time:
//   reading plus solving, in process) and by the `csdp` executable (time: wall time of the process,
//   which also reads the file and writes its solution; CSDP's own "Elapsed time" line is reported
//   beside it when its build prints one — Debian's does not). Accuracy: relative error of each
//   objective against optimal_values.tsv (against CSDP for hinf12, whose published value is
//   inaccurate); for infp1 / infd1 the status.
//
//   SOCPs vs CVXOPT (cvxopt_peer.py under Debian's python3-cvxopt, both at tolerance 1e-8): seeded
//   problems shaped like a CQDC step (DESIGN.md: min ½vᵀQv − τᵀv s.t. J_i v + e_i ∈ Q³, n = 22,
//   20 contacts) and like a trajectory-optimization subproblem (T = 20 knots: linearized dynamics
//   as equalities, trust-region cones ‖δu_t‖ ≤ ε, friction cones on λ̄_t + B_λ δu_t, quadratic
//   tracking and smoothness cost). Times are medians of repeated solves (ours: Setup + Solve,
//   and beside it UpdateData + Solve on a solver set up once; CVXOPT: one coneqp call); accuracy is
//   the relative objective difference.
//
// Each row: problem, our time, peer time, ratio (ours / peer), accuracy; each section ends with the
// geometric mean of the ratios.
#pragma once

#include <string>

namespace contactplan::cli {

struct ConicBenchOptions {
  bool json = false;       // One JSON object instead of tables.
  std::string sdplib_dir;  // Directory with the SDPLIB .dat-s files and optimal_values.tsv.
  std::string csdp = "csdp";
  std::string python = "/usr/bin/python3";  // Debian's interpreter, which has python3-cvxopt.
  std::string cvxopt_peer = CONTACTPLAN_CVXOPT_PEER;  // contactplan/opt/test/cvxopt_peer.py.
};

// Runs the benchmark and prints the tables. Returns 0 when every problem ended with the expected
// status for our solver and every peer ran (the peers' statuses are in the table: CSDP does not
// reach the tolerances on some SDPLIB problems), 1 otherwise; throws io::InputError for a missing
// or unreadable SDPLIB directory or optimal_values.tsv, or a malformed problem file.
int RunConicBench(const ConicBenchOptions& options);

}  // namespace contactplan::cli
