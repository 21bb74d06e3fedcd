// ContactQuery::Compute allocates nothing once its ContactSet has reached its size
// (contactplan/testing/counting_allocator.h).
#include <gtest/gtest.h>

#include <vector>

#include "contactplan/contact/contact_query.h"
#include "contactplan/contact/test/test_scene.h"
#include "contactplan/testing/counting_allocator.h"

namespace contactplan::contact {
namespace {

using contactplan::testing::CountAllocations;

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
  int total = 0;
  const long during = CountAllocations([&] {
    for (int repeat = 0; repeat < 10; ++repeat) {
      for (const Eigen::VectorXd& q : configurations) {
        data.SetConfiguration(q);
        query.Compute(&data, &contacts, repeat % 2 == 0);
        total += contacts.size();
      }
    }
  });
  EXPECT_EQ(during, 0) << "allocations during " << 10 * configurations.size() << " Compute calls";
  EXPECT_GT(total, 0);

  // The counter works: a fresh set must allocate.
  ContactSet fresh;
  EXPECT_GT(CountAllocations([&] { query.Compute(&data, &fresh); }), 0);
}

}  // namespace
}  // namespace contactplan::contact
