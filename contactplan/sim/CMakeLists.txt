add_library(contactplan_sim step_problem.cc barrier_step.cc exact_step.cc cqdc.cc mujoco_plant.cc
                            rollout.cc randomized.cc)
target_link_libraries(contactplan_sim PUBLIC Eigen3::Eigen contactplan_io contactplan_opt contactplan_contact
                      contactplan_model TBB::tbb)

if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(sim_barrier_step_test SOURCES test/barrier_step_test.cc LIBS contactplan_sim)
  # Allocation tests are their own binaries: they link the counting allocator.
  contactplan_add_test(sim_barrier_step_alloc_test SOURCES test/barrier_step_alloc_test.cc
                       LIBS contactplan_sim contactplan_testing)
  contactplan_add_test(sim_cqdc_alloc_test SOURCES test/cqdc_alloc_test.cc
                       LIBS contactplan_sim contactplan_testing)
  contactplan_add_test(sim_cqdc_test SOURCES test/cqdc_test.cc LIBS contactplan_sim)
  contactplan_add_test(sim_randomized_test SOURCES test/randomized_test.cc LIBS contactplan_sim)
endif()
