add_library(contactplan_io error.cc atomic_file.cc json_eigen.cc temporary_directory.cc)
target_link_libraries(contactplan_io PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)

if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(io_test SOURCES test/atomic_file_test.cc LIBS contactplan_io)
endif()
