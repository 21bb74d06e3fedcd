add_library(contactplan_cli cli_common.cc cmd_info.cc cmd_sim.cc bench_sim.cc)
target_compile_definitions(contactplan_cli PRIVATE CONTACTPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(contactplan_cli PUBLIC contactplan_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
# `conic` and `bench conic` (cmd_conic.h); the bench runs the CVXOPT peer script of the opt tests.
target_sources(contactplan_cli PRIVATE cmd_conic.cc bench_conic.cc)
target_link_libraries(contactplan_cli PUBLIC contactplan_opt)
target_compile_definitions(contactplan_cli PRIVATE
  CONTACTPLAN_CVXOPT_PEER="${PROJECT_SOURCE_DIR}/contactplan/opt/test/cvxopt_peer.py")

# `plan` and `bench mpc` (cmd_plan.h): the local planners of contactplan/plan/local.
target_sources(contactplan_cli PRIVATE cmd_plan.cc bench_mpc.cc)
target_link_libraries(contactplan_cli PUBLIC contactplan_plan_local)

# `view` (cmd_view.h): the playback page with the embedded viewer bundle, and the gnuplot plots.
target_sources(contactplan_cli PRIVATE cmd_view.cc view_page.cc plots.cc)
target_link_libraries(contactplan_cli PUBLIC contactplan_viewer_bundle)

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
  contactplan_add_test(cli_conic_test SOURCES test/cli_conic_test.cc LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_conic_test PRIVATE CONTACTPLAN_CLI="$<TARGET_FILE:contactplan>")
  add_dependencies(cli_conic_test contactplan)
  contactplan_add_test(cli_plan_test SOURCES test/cli_plan_test.cc LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_plan_test PRIVATE CONTACTPLAN_CLI="$<TARGET_FILE:contactplan>")
  add_dependencies(cli_plan_test contactplan)
  contactplan_add_test(cli_view_test SOURCES test/cli_view_test.cc LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_view_test PRIVATE CONTACTPLAN_CLI="$<TARGET_FILE:contactplan>")
  add_dependencies(cli_view_test contactplan)
endif()
