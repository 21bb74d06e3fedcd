// Timings of the conic solver on CQDC-shaped SOCPs (DESIGN.md, "The CQDC step"):
//   min ½vᵀQv − τᵀv  s.t.  J v + e ∈ Q³ × … × Q³  (n = 22, 20 cones of dimension 3),
// dense KKT path (cold, warm from the previous step's solution) vs the sparse path, and the cost of
// one derivative (JVP) at the solution. Also the sparse path on a trajectory-optimization-shaped
// SOCP (testing::RandomTrajoptProblem), cold from Setup (AMD + symbolic analysis included) and from
// UpdateData on a solver set up once (as trajopt reuses it across trust-region iterations).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/trajopt_problem.h"

namespace contactplan::opt {
namespace {

ConicProblem CqdcProblem(int n, int cones, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> gap(0.01, 0.2);
  const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(gen); });
  const Eigen::MatrixXd Q = M * M.transpose() / n + Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd J = Eigen::MatrixXd::NullaryExpr(3 * cones, n, [&] { return normal(gen); });
  ConicProblem pr;
  const Eigen::MatrixXd Q_upper = Q.triangularView<Eigen::Upper>();
  pr.P = Q_upper.sparseView();
  pr.c = Eigen::VectorXd::NullaryExpr(n, [&] { return 3.0 * normal(gen); });
  pr.A = (-J).sparseView();
  pr.b = Eigen::VectorXd::Zero(3 * cones);
  for (int i = 0; i < cones; ++i) pr.b[3 * i] = gap(gen);
  pr.cones.second_order.assign(cones, 3);
  return pr;
}

ConicProblem AllegroTrajoptProblem(unsigned seed) {
  return testing::RandomTrajoptProblem(10, 16, 23, 6, seed);
}

// Setup + Solve (what the one-shot opt::Solve costs), on the KKT path state.range(0) (a
// KktMethod: the full or the reduced sparse matrix).
void BM_TrajoptSocpSparseSetupSolve(benchmark::State& state) {
  const ConicProblem pr = AllegroTrajoptProblem(1);
  SolverOptions o;
  o.kkt_method = static_cast<KktMethod>(state.range(0));
  int iterations = 0;
  SolveStatus status = SolveStatus::kSolved;
  for (auto _ : state) {
    ConicSolver solver;
    solver.Setup(pr, o);
    const SolveResult& r = solver.Solve();
    iterations = r.iterations;
    status = r.status;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["ipm_iterations"] = iterations;
  if (status != SolveStatus::kSolved) state.SkipWithError("not solved");
}

// UpdateData + Solve on a solver set up once, alternating between two problems of one structure
// (ipm_iterations: those of the first); KKT path as above.
void BM_TrajoptSocpSparseUpdateSolve(benchmark::State& state) {
  const ConicProblem problems[2] = {AllegroTrajoptProblem(1), AllegroTrajoptProblem(2)};
  SolverOptions o;
  o.kkt_method = static_cast<KktMethod>(state.range(0));
  ConicSolver solver;
  solver.Setup(problems[1], o);
  int iterations = 0, k = 0;
  SolveStatus status = SolveStatus::kSolved;
  for (auto _ : state) {
    solver.UpdateData(problems[k]);
    const SolveResult& r = solver.Solve();
    if (k == 0) iterations = r.iterations;
    k = 1 - k;
    if (r.status != SolveStatus::kSolved) status = r.status;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["ipm_iterations"] = iterations;
  if (status != SolveStatus::kSolved) state.SkipWithError("not solved");
}

void RunCold(benchmark::State& state, KktMethod method) {
  const ConicProblem pr =
      CqdcProblem(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 1);
  SolverOptions o;
  o.kkt_method = method;
  ConicSolver solver;
  solver.Setup(pr, o);
  int iterations = 0;
  for (auto _ : state) {
    const SolveResult& r = solver.Solve();
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["ipm_iterations"] = iterations;
  if (solver.result().status != SolveStatus::kSolved) state.SkipWithError("not solved");
}

void BM_CqdcSocpDenseCold(benchmark::State& state) { RunCold(state, KktMethod::kDense); }
void BM_CqdcSocpSparseCold(benchmark::State& state) { RunCold(state, KktMethod::kSparse); }

// Warm start from the solution of the previous step (forces changed by 1%).
void BM_CqdcSocpDenseWarm(benchmark::State& state) {
  const ConicProblem pr =
      CqdcProblem(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 1);
  ConicProblem next = pr;
  next.c *= 1.01;
  SolverOptions o;
  o.kkt_method = KktMethod::kDense;
  ConicSolver solver;
  solver.Setup(pr, o);
  const SolveResult previous = solver.Solve();
  solver.UpdateData(next);
  int iterations = 0;
  for (auto _ : state) {
    const SolveResult& r = solver.Solve(previous.x, previous.s, previous.y);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["ipm_iterations"] = iterations;
  if (solver.result().status != SolveStatus::kSolved) state.SkipWithError("not solved");
}

// One forward derivative w.r.t. c (the generalized-force direction of a CQDC input perturbation),
// including the one-time factorization of the derivative system after each solve.
void BM_CqdcSocpDerivative(benchmark::State& state) {
  const ConicProblem pr = CqdcProblem(22, 20, 1);
  ConicSolver solver;
  solver.Setup(pr, {});
  ConicDerivative d;
  d.dc = Eigen::VectorXd::Ones(22);
  for (auto _ : state) {
    state.PauseTiming();
    solver.Solve();
    state.ResumeTiming();
    const ConicSolutionDerivative dsol = solver.Derivative(d);
    benchmark::DoNotOptimize(dsol.dx.data());
  }
}

BENCHMARK(BM_CqdcSocpDenseCold)->Args({22, 20})->Args({60, 40})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CqdcSocpDenseWarm)->Args({22, 20})->Args({60, 40})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CqdcSocpSparseCold)->Args({22, 20})->Args({60, 40})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CqdcSocpDerivative)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrajoptSocpSparseSetupSolve)
    ->Arg(static_cast<int>(KktMethod::kSparse))
    ->Arg(static_cast<int>(KktMethod::kSparseNormal))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrajoptSocpSparseUpdateSolve)
    ->Arg(static_cast<int>(KktMethod::kSparse))
    ->Arg(static_cast<int>(KktMethod::kSparseNormal))
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace contactplan::opt

BENCHMARK_MAIN();
