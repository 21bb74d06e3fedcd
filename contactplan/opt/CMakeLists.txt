add_library(contactplan_opt conic_problem.cc)
target_link_libraries(contactplan_opt PUBLIC Eigen3::Eigen contactplan_io)

# Problem file formats: SDPA sparse (SDPLIB) and the JSON format of docs/conic-format.md.
target_sources(contactplan_opt PRIVATE sdpa_format.cc conic_json.cc)
target_link_libraries(contactplan_opt PUBLIC nlohmann_json::nlohmann_json)
if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(opt_format_test SOURCES test/sdpa_format_test.cc test/conic_json_test.cc
                       LIBS contactplan_opt)
  # Peers: CVXOPT on random LP/QP/SOCP/SDPs; SDPLIB (one ctest case per problem, reported skipped,
  # i.e. not run, when CONTACTPLAN_SDPLIB is not set).
  contactplan_add_test(opt_cvxopt_peer_test SOURCES test/cvxopt_peer_test.cc LIBS contactplan_opt)
  add_executable(opt_sdplib_test test/sdplib_test.cc)
  target_link_libraries(opt_sdplib_test PRIVATE contactplan_opt GTest::gtest GTest::gtest_main)
  gtest_discover_tests(opt_sdplib_test DISCOVERY_TIMEOUT 60
                       PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()

# Conic interior-point solver (cones, KKT linear algebra, IPM and derivatives).
target_sources(contactplan_opt PRIVATE cones.cc kkt.cc conic_solver.cc)
target_link_libraries(contactplan_opt PRIVATE contactplan_cholmod)
if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(conic_solver_test SOURCES test/conic_solver_lp_socp_test.cc
                       test/conic_solver_derivative_test.cc test/conic_solver_warm_start_test.cc
                       test/conic_solver_sdp_test.cc test/dense_kkt_test.cc LIBS contactplan_opt)
  contactplan_add_test(conic_solver_alloc_test SOURCES test/conic_solver_alloc_test.cc
                       LIBS contactplan_opt contactplan_testing contactplan_cholmod)
  contactplan_add_test(sparse_normal_kkt_test SOURCES test/sparse_normal_kkt_test.cc
                       LIBS contactplan_opt)
endif()
