add_library(contactplan_plan_local local_model.cc goal.cc trajopt.cc mpc.cc
                                  planner_options.cc goal_set.cc validation.cc local_plan.cc)
target_link_libraries(contactplan_plan_local PUBLIC Eigen3::Eigen contactplan_io contactplan_opt
                      contactplan_model contactplan_sim yaml-cpp)

if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(plan_local_model_test SOURCES test/local_model_test.cc
                       LIBS contactplan_plan_local)
  contactplan_add_test(plan_trajopt_test SOURCES test/trajopt_test.cc LIBS contactplan_plan_local)
  contactplan_add_test(plan_mpc_test SOURCES test/mpc_test.cc LIBS contactplan_plan_local)
  contactplan_add_test(plan_goal_set_test SOURCES test/goal_set_test.cc LIBS contactplan_plan_local)
  contactplan_add_test(plan_planner_options_test SOURCES test/planner_options_test.cc
                       LIBS contactplan_plan_local)
endif()
