// Counts heap allocations during warm solves. The global operator new is replaced, and so are the C
// allocation functions (Eigen allocates with std::malloc, not operator new), forwarding to glibc's
// __libc_* entry points. Sanitizer builds, whose runtimes own malloc, count operator new only.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "contactplan/sim/barrier_step.h"
#include "contactplan/sim/test/random_step_problem.h"

#if defined(__SANITIZE_ADDRESS__)
#define CONTACTPLAN_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CONTACTPLAN_COUNT_MALLOC 0
#endif
#endif
#ifndef CONTACTPLAN_COUNT_MALLOC
#define CONTACTPLAN_COUNT_MALLOC 1
#endif

namespace {

std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void Count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

#if CONTACTPLAN_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);

void* malloc(std::size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  Count();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  Count();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) {
  Count();
  *pointer = __libc_memalign(alignment, size);
  return *pointer != nullptr ? 0 : ENOMEM;
}
void free(void* pointer) { __libc_free(pointer); }
}
#endif

void* operator new(std::size_t size) {
#if CONTACTPLAN_COUNT_MALLOC
  void* pointer = __libc_malloc(size == 0 ? 1 : size);
#else
  void* pointer = std::malloc(size == 0 ? 1 : size);
#endif
  Count();
  if (pointer == nullptr) throw std::bad_alloc();
  return pointer;
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* pointer) noexcept { std::free(pointer); }
void operator delete[](void* pointer) noexcept { std::free(pointer); }
void operator delete(void* pointer, std::size_t) noexcept { std::free(pointer); }
void operator delete[](void* pointer, std::size_t) noexcept { std::free(pointer); }

namespace contactplan::sim {
namespace {

// Heap allocations made by `body`.
template <typename Body>
long CountAllocations(Body body) {
  allocations.store(0);
  counting.store(true);
  body();
  counting.store(false);
  return allocations.load();
}

TEST(AllocationCounter, SeesOperatorNewAndEigenBuffers) {
  int* volatile pointer = nullptr;
  EXPECT_EQ(CountAllocations([&] { pointer = new int(3); }), 1);
  delete pointer;
  if (CONTACTPLAN_COUNT_MALLOC) {
    EXPECT_EQ(CountAllocations([] {
                Eigen::VectorXd v(100);
                v.setOnes();
              }),
              1);
  }
}

// Solves + differentiates once (warm-up), then counts allocations of solving + differentiating
// `second` with the same sizes; `second_result` receives that solve's result when non-null.
long WarmAllocations(const StepProblem& first, const StepProblem& second,
                     const BarrierOptions& options, int num_parameters, bool with_dJc,
                     BarrierResult* second_result = nullptr) {
  StepProblemTangent tangent;
  tangent.dtau = Eigen::MatrixXd::Ones(first.num_velocities(), num_parameters);
  tangent.dphi = Eigen::MatrixXd::Ones(first.num_contacts(), num_parameters);
  if (with_dJc) tangent.dJc.assign(num_parameters, 0.1 * first.Jc);
  BarrierWorkspace workspace;
  BarrierResult result;
  StepDerivatives derivatives;
  SolveBarrierStep(first, options, &workspace, &result);
  EXPECT_EQ(result.status, BarrierStatus::kConverged) << result.Summary();
  EXPECT_TRUE(ComputeBarrierStepDerivatives(first, tangent, &workspace, &derivatives));
  bool derivatives_ok = false;
  const long count = CountAllocations([&] {
    SolveBarrierStep(second, options, &workspace, &result);
    derivatives_ok = ComputeBarrierStepDerivatives(second, tangent, &workspace, &derivatives);
  });
  EXPECT_EQ(result.status, BarrierStatus::kConverged) << result.Summary();
  EXPECT_TRUE(derivatives_ok);
  if (second_result != nullptr) *second_result = result;
  return count;
}

TEST(BarrierStepAllocations, WarmIcecreamSolveAndDerivativesDoNotAllocate) {
  const StepProblem first = RandomStepProblem(22, 16, 2, 1);
  StepProblem second = first;
  second.tau = RandomStepProblem(22, 16, 2, 2).tau;
  BarrierOptions options;
  EXPECT_EQ(WarmAllocations(first, second, options, 38, false), 0);
  EXPECT_EQ(WarmAllocations(first, second, options, 3, true), 0);
}

TEST(BarrierStepAllocations, WarmPlanarPyramidSolveAndDerivativesDoNotAllocate) {
  const StepProblem first = RandomStepProblem(7, 4, 1, 3);
  const StepProblem second = RandomStepProblem(7, 4, 1, 4);
  BarrierOptions options;
  options.cone = ConeModel::kPyramid;
  EXPECT_EQ(WarmAllocations(first, second, options, 4, false), 0);
}

TEST(BarrierStepAllocations, WarmPhase1AndContinuationDoNotAllocate) {
  StepProblem penetrating = RandomStepProblem(8, 2, 2, 5);
  penetrating.phi << -0.02, -0.01;
  BarrierOptions options;
  BarrierResult result;
  EXPECT_EQ(WarmAllocations(penetrating, penetrating, options, 4, false, &result), 0);
  EXPECT_GT(result.phase1_iterations, 0);

  const StepProblem stiff = RandomStepProblem(10, 12, 2, 41);
  options.kappa = 1e4;
  options.max_newton_iterations = 12;
  EXPECT_EQ(WarmAllocations(stiff, stiff, options, 4, false, &result), 0);
  EXPECT_GT(result.continuation_stages, 0);
}

}  // namespace
}  // namespace contactplan::sim
