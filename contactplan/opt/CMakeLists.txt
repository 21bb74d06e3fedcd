add_library(contactplan_opt conic_problem.cc)
target_link_libraries(contactplan_opt PUBLIC Eigen3::Eigen contactplan_io)
