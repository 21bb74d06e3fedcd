// The dense path allocates nothing on the heap once set up: re-solves, warm starts and UpdateData
// run under the counting allocator (contactplan/testing/counting_allocator.h).
#include <gtest/gtest.h>

#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/conic_solver_test_util.h"
#include "contactplan/testing/counting_allocator.h"

namespace contactplan::opt {
namespace {

TEST(ConicSolverAllocation, DensePathSolvesWithoutHeapAllocation) {
  const ConicProblem pr = testing::RandomCqdcProblem(22, 20, 3);
  ConicProblem next = pr;
  next.c *= 1.1;
  SolverOptions o;
  o.kkt_method = KktMethod::kDense;
  ConicSolver solver;
  solver.Setup(pr, o);
  const SolveResult first = solver.Solve();
  ASSERT_EQ(first.status, SolveStatus::kSolved);
  SolveStatus status = SolveStatus::kNumericalError;
  const long allocations = contactplan::testing::CountAllocations([&] {
    solver.Solve();
    solver.UpdateData(next);
    solver.Solve(first.x, first.s, first.y);
    status = solver.result().status;
  });
  EXPECT_EQ(status, SolveStatus::kSolved);
  EXPECT_EQ(allocations, 0);
}

TEST(ConicSolverAllocation, DensePathBatchedDerivativesWithoutHeapAllocation) {
  const ConicProblem pr = testing::RandomCqdcProblem(22, 20, 4);
  SolverOptions o;
  o.kkt_method = KktMethod::kDense;
  ConicSolver solver;
  solver.Setup(pr, o);
  ASSERT_EQ(solver.Solve().status, SolveStatus::kSolved);
  const Eigen::MatrixXd dc = Eigen::MatrixXd::Random(pr.c.size(), 38);
  const Eigen::MatrixXd db = Eigen::MatrixXd::Random(pr.b.size(), 38);
  ConicSolutionDerivatives out;
  solver.Derivatives(dc, db, &out);
  const Eigen::MatrixXd dx_first = out.dx;
  const long allocations =
      contactplan::testing::CountAllocations([&] { solver.Derivatives(dc, db, &out); });
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(out.dx, dx_first);
}

}  // namespace
}  // namespace contactplan::opt
