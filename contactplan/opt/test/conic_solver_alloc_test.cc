// The dense path allocates nothing on the heap once set up: re-solves, warm starts and UpdateData
// run while malloc and operator new count calls (Eigen allocates through malloc). The C allocation
// functions forward to glibc's __libc_* entry points; sanitizer builds count operator new only.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/conic_solver_test_util.h"

#if defined(__SANITIZE_ADDRESS__)
#define CONIC_ALLOC_TEST_HOOK_MALLOC 0
#else
#define CONIC_ALLOC_TEST_HOOK_MALLOC 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void CountAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if CONIC_ALLOC_TEST_HOOK_MALLOC
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void __libc_free(void* pointer);
void* malloc(std::size_t size) {
  CountAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  CountAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  CountAllocation();
  return __libc_realloc(pointer, size);
}
void free(void* pointer) { __libc_free(pointer); }
}
#endif

void* operator new(std::size_t size) {
  CountAllocation();
  const bool counting = g_counting.exchange(false);
  void* pointer = std::malloc(size ? size : 1);
  g_counting = counting;
  if (pointer == nullptr) throw std::bad_alloc();
  return pointer;
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* pointer) noexcept { std::free(pointer); }
void operator delete[](void* pointer) noexcept { std::free(pointer); }
void operator delete(void* pointer, std::size_t) noexcept { std::free(pointer); }
void operator delete[](void* pointer, std::size_t) noexcept { std::free(pointer); }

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
  g_allocations = 0;
  g_counting = true;
  solver.Solve();
  solver.UpdateData(next);
  solver.Solve(first.x, first.s, first.y);
  const SolveStatus status = solver.result().status;
  g_counting = false;
  EXPECT_EQ(status, SolveStatus::kSolved);
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace contactplan::opt
