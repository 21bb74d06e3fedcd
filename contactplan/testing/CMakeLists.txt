# Test-only helpers shared by the layers' test suites.
add_library(contactplan_testing STATIC counting_allocator.cc)

contactplan_add_test(counting_allocator_test SOURCES test/counting_allocator_test.cc
                     LIBS contactplan_testing Eigen3::Eigen)
