// ContactQuery::Compute allocates nothing once its ContactSet has reached its size: global
// operator new is replaced by a counting one (this test is its own executable).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "contactplan/contact/contact_query.h"
#include "contactplan/contact/test/test_scene.h"

namespace {
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace contactplan::contact {
namespace {

TEST(ContactAllocationTest, RepeatedComputeAllocatesNothing) {
  const auto model = test::LoadScene(test::AllegroClassHandMjcf(), test::AllegroClassHandTask());
  const ContactQuery query(model);
  model::Data data(model);
  std::vector<Eigen::VectorXd> configurations = {model->q_start()};
  for (unsigned seed = 1; seed <= 4; ++seed) {
    configurations.push_back(test::PerturbedConfiguration(*model, model->q_start(), 0.05, seed));
  }
  ContactSet contacts;
  for (const Eigen::VectorXd& q : configurations) {  // Warm-up: the set reaches its largest size.
    data.SetConfiguration(q);
    query.Compute(&data, &contacts);
  }
  const long before = allocations.load();
  int total = 0;
  for (int repeat = 0; repeat < 10; ++repeat) {
    for (const Eigen::VectorXd& q : configurations) {
      data.SetConfiguration(q);
      query.Compute(&data, &contacts, repeat % 2 == 0);
      total += contacts.size();
    }
  }
  const long during = allocations.load() - before;
  EXPECT_EQ(during, 0) << "allocations during " << 10 * configurations.size() << " Compute calls";
  EXPECT_GT(total, 0);

  // The counter works: a fresh set must allocate.
  const long fresh_before = allocations.load();
  ContactSet fresh;
  query.Compute(&data, &fresh);
  EXPECT_GT(allocations.load() - fresh_before, 0);
}

}  // namespace
}  // namespace contactplan::contact
