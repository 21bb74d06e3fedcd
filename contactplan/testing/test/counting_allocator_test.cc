#include "contactplan/testing/counting_allocator.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace contactplan::testing {
namespace {

TEST(CountingAllocator, SeesOperatorNewAndEigenBuffers) {
  int* volatile pointer = nullptr;
  EXPECT_EQ(CountAllocations([&] { pointer = new int(3); }), 1);
  delete pointer;
  EXPECT_EQ(CountAllocations([] {}), 0);
  if (CountsMalloc()) {
    EXPECT_EQ(CountAllocations([] {
                Eigen::VectorXd v(100);
                v.setOnes();
              }),
              1);
  }
}

}  // namespace
}  // namespace contactplan::testing
