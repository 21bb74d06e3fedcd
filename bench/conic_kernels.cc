// Timings of the conic solver on CQDC-shaped SOCPs (DESIGN.md, "The CQDC step"):
//   min ½vᵀQv − τᵀv  s.t.  J v + e ∈ Q³ × … × Q³  (n = 22, 20 cones of dimension 3),
// dense KKT path (cold, warm from the previous step's solution) vs the sparse path, and the cost of
// one derivative (JVP) at the solution.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>

#include "contactplan/opt/conic_solver.h"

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

}  // namespace
}  // namespace contactplan::opt

BENCHMARK_MAIN();
