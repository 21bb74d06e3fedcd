// Reuse of a ConicSolver workspace: UpdateData with new values, warm starts from a previous
// solution.
#include <gtest/gtest.h>

#include "contactplan/io/error.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/conic_solver_test_util.h"

namespace contactplan::opt {
namespace {

// The next CQDC step: same contacts, slightly different generalized forces and gaps.
ConicProblem NextStep(const ConicProblem& pr, double eps) {
  ConicProblem q = pr;
  for (int i = 0; i < q.c.size(); ++i) q.c[i] += eps * std::sin(1.0 + i);
  for (int i = 0; i < q.b.size(); i += 3) q.b[i] *= 1.0 + eps * std::cos(2.0 + i);
  return q;
}

TEST(ConicSolverReuse, UpdateDataMatchesAFreshSetup) {
  for (KktMethod method : {KktMethod::kDense, KktMethod::kSparse}) {
    const ConicProblem pr = testing::RandomCqdcProblem(22, 20, 7);
    const ConicProblem next = NextStep(pr, 0.05);
    SolverOptions o;
    o.kkt_method = method;
    ConicSolver reused;
    reused.Setup(pr, o);
    ASSERT_EQ(reused.Solve().status, SolveStatus::kSolved);
    reused.UpdateData(next);
    const SolveResult& r = reused.Solve();
    testing::ExpectOptimal(next, r, 1e-7);
    const SolveResult fresh = Solve(next, o);
    EXPECT_LE((r.x - fresh.x).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_EQ(r.iterations, fresh.iterations);
  }
}

// Setup on a solver that was set up and solved before (it keeps its KKT workspace when the method
// is unchanged) gives what a fresh solver gives, for a new structure and across methods.
TEST(ConicSolverReuse, SetupOfANewStructureMatchesAFreshSolver) {
  const ConicProblem problems[] = {testing::RandomCqdcProblem(22, 20, 3),
                                   testing::RandomCqdcProblem(30, 12, 4),
                                   testing::RandomCqdcProblem(22, 20, 5), testing::SmallLp()};
  for (KktMethod method : {KktMethod::kDense, KktMethod::kSparse}) {
    ConicSolver reused;
    SolverOptions o = testing::WithKkt(method);
    for (const ConicProblem& pr : problems) {
      reused.Setup(pr, o);
      const SolveResult& r = reused.Solve();
      const SolveResult fresh = Solve(pr, o);
      ASSERT_EQ(r.status, fresh.status);
      EXPECT_EQ(r.iterations, fresh.iterations);
      EXPECT_LE((r.x - fresh.x).lpNorm<Eigen::Infinity>(), 1e-14);
      EXPECT_LE((r.y - fresh.y).lpNorm<Eigen::Infinity>(), 1e-14);
    }
    // The other method on the same solver: a new KKT solver.
    o.kkt_method = method == KktMethod::kDense ? KktMethod::kSparse : KktMethod::kDense;
    reused.Setup(problems[0], o);
    const SolveResult& r = reused.Solve();
    const SolveResult fresh = Solve(problems[0], o);
    EXPECT_EQ(r.iterations, fresh.iterations);
    EXPECT_LE((r.x - fresh.x).lpNorm<Eigen::Infinity>(), 1e-14);
  }
}

TEST(ConicSolverReuse, WarmStartGivesTheSameAnswerInFewerIterations) {
  int cold_total = 0, warm_total = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const ConicProblem pr = testing::RandomCqdcProblem(22, 20, seed);
    const ConicProblem next = NextStep(pr, 0.01);
    ConicSolver solver;
    solver.Setup(pr, {});
    const SolveResult first = solver.Solve();
    ASSERT_EQ(first.status, SolveStatus::kSolved);
    solver.UpdateData(next);
    const SolveResult cold = solver.Solve();
    const SolveResult warm = solver.Solve(first.x, first.s, first.y);
    testing::ExpectOptimal(next, cold, 1e-7);
    testing::ExpectOptimal(next, warm, 1e-7);
    // Both meet the 1e-8 gap tolerance; on a strongly convex QP that pins x to ~√(2·gap).
    EXPECT_LE((warm.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-4) << "seed " << seed;
    EXPECT_LT(warm.iterations, cold.iterations) << "seed " << seed;
    cold_total += cold.iterations;
    warm_total += warm.iterations;
  }
  RecordProperty("cold_iterations", cold_total);
  RecordProperty("warm_iterations", warm_total);
}

TEST(ConicSolverReuse, UpdateDataRejectsADifferentStructure) {
  const ConicProblem pr = testing::RandomCqdcProblem(8, 3, 1);
  ConicSolver solver;
  solver.Setup(pr, {});
  ConicProblem other = pr;
  other.cones.second_order = {3, 6};
  EXPECT_FALSE(solver.HasStructure(other));
  EXPECT_THROW(solver.UpdateData(other), io::InputError);
  other = pr;
  other.A.coeffRef(0, 0) = 0.0;
  other.A.prune(0.0);
  EXPECT_FALSE(solver.HasStructure(other));
  EXPECT_THROW(solver.UpdateData(other), io::InputError);
}

TEST(ConicSolverReuse, HasStructureIsTrueForNewValuesOnTheSamePatterns) {
  const ConicProblem pr = testing::RandomCqdcProblem(8, 3, 1);
  ConicSolver solver;
  EXPECT_FALSE(solver.HasStructure(pr));
  SolverOptions o;
  o.kkt_method = KktMethod::kSparse;
  solver.Setup(pr, o);
  EXPECT_TRUE(solver.HasStructure(pr));
  const ConicProblem next = NextStep(pr, 0.05);
  EXPECT_TRUE(solver.HasStructure(next));
  solver.UpdateData(next);
  EXPECT_EQ(solver.Solve().status, SolveStatus::kSolved);
}

}  // namespace
}  // namespace contactplan::opt
