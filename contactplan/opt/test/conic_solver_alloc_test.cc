// The conic solver allocates nothing on the heap once set up: re-solves, warm starts and
// UpdateData run under the counting allocator (contactplan/testing/counting_allocator.h). On the
// sparse paths CHOLMOD allocates and frees a few work blocks in each factorization and solve;
// those are counted through SuiteSparse_config's allocation functions, and nothing else may
// allocate.
#include <SuiteSparse_config.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/conic_solver_test_util.h"
#include "contactplan/opt/test/trajopt_problem.h"
#include "contactplan/testing/counting_allocator.h"

namespace contactplan::opt {
namespace {

// SuiteSparse 5 (Debian 12) exposes its allocation functions as the SuiteSparse_config struct;
// SuiteSparse 7 replaces the struct by SuiteSparse_config_*_func_set and _get.
std::atomic<long> cholmod_allocations{0};
void* CountedMalloc(size_t size) {
  ++cholmod_allocations;
  return std::malloc(size);
}
void* CountedCalloc(size_t count, size_t size) {
  ++cholmod_allocations;
  return std::calloc(count, size);
}
void* CountedRealloc(void* p, size_t size) {
  ++cholmod_allocations;
  return std::realloc(p, size);
}

// Sets `pr` up on `method`, solves it, then counts the allocations of a re-solve, an UpdateData
// to `pr` with c scaled by 1.1 and a warm-started solve; *cholmod gets CHOLMOD's share.
long ResolveAllocations(const ConicProblem& pr, KktMethod method, long* cholmod,
                        SolveStatus* status) {
  ConicProblem next = pr;
  next.c *= 1.1;
  ConicSolver solver;
  solver.Setup(pr, testing::WithKkt(method));
  const SolveResult first = solver.Solve();
  EXPECT_EQ(first.status, SolveStatus::kSolved) << first.summary();
  const SuiteSparse_config_struct saved = SuiteSparse_config;
  SuiteSparse_config.malloc_func = CountedMalloc;
  SuiteSparse_config.calloc_func = CountedCalloc;
  SuiteSparse_config.realloc_func = CountedRealloc;
  cholmod_allocations = 0;
  const long allocations = contactplan::testing::CountAllocations([&] {
    solver.Solve();
    solver.UpdateData(next);
    solver.Solve(first.x, first.s, first.y);
    *status = solver.result().status;
  });
  SuiteSparse_config = saved;
  // Under sanitizers only operator new is counted, and CHOLMOD allocates with malloc.
  *cholmod = contactplan::testing::CountsMalloc() ? cholmod_allocations.load() : 0;
  return allocations;
}

TEST(ConicSolverAllocation, DensePathSolvesWithoutHeapAllocation) {
  long cholmod = 0;
  SolveStatus status = SolveStatus::kNumericalError;
  EXPECT_EQ(ResolveAllocations(testing::RandomCqdcProblem(22, 20, 3), KktMethod::kDense, &cholmod,
                               &status),
            0);
  EXPECT_EQ(status, SolveStatus::kSolved);
  EXPECT_EQ(cholmod, 0);
}

TEST(ConicSolverAllocation, SparsePathsAllocateOnlyCholmodsWork) {
  const ConicProblem pr = testing::RandomTrajoptProblem(6, 8, 10, 2, 2);
  for (KktMethod method : {KktMethod::kSparse, KktMethod::kSparseNormal}) {
    long cholmod = 0;
    SolveStatus status = SolveStatus::kNumericalError;
    EXPECT_EQ(ResolveAllocations(pr, method, &cholmod, &status), cholmod)
        << "method " << static_cast<int>(method);
    EXPECT_EQ(status, SolveStatus::kSolved);
  }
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
