add_library(contactplan_cli cli_common.cc cmd_info.cc cmd_sim.cc)
target_link_libraries(contactplan_cli PUBLIC contactplan_sim CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(contactplan main.cc)
target_compile_definitions(contactplan PRIVATE CONTACTPLAN_VERSION="${PROJECT_VERSION}")
target_link_libraries(contactplan PRIVATE contactplan_cli)

if(CONTACTPLAN_FUZZ)
  add_executable(fuzz_task_file fuzz_task_file.cc)
  target_link_options(fuzz_task_file PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_task_file PRIVATE contactplan_model)
endif()

if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(cli_test SOURCES test/cli_test.cc LIBS)
  target_compile_definitions(cli_test PRIVATE CONTACTPLAN_CLI="$<TARGET_FILE:contactplan>")
  add_dependencies(cli_test contactplan)
endif()
