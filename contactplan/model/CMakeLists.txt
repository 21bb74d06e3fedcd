add_library(contactplan_model task.cc mjcf_compat.cc model.cc)
target_link_libraries(contactplan_model PUBLIC Eigen3::Eigen contactplan_mujoco yaml-cpp contactplan_io)

if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(model_task_test SOURCES test/task_test.cc LIBS contactplan_model)
endif()
