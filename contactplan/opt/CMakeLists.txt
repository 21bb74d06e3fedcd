add_library(contactplan_opt conic_problem.cc)
target_link_libraries(contactplan_opt PUBLIC Eigen3::Eigen contactplan_io)

# Problem file formats: SDPA sparse (SDPLIB) and the JSON format of docs/conic-format.md.
target_sources(contactplan_opt PRIVATE sdpa_format.cc conic_json.cc)
target_link_libraries(contactplan_opt PUBLIC nlohmann_json::nlohmann_json)
if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(opt_format_test SOURCES test/sdpa_format_test.cc test/conic_json_test.cc
                       LIBS contactplan_opt)
endif()
