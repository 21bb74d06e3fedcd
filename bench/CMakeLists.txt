find_package(benchmark REQUIRED)

add_executable(contact_kernels contact_kernels.cc)
target_compile_definitions(contact_kernels PRIVATE CONTACTPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(contact_kernels PRIVATE contactplan_contact benchmark::benchmark)

add_executable(barrier_step_kernels barrier_step_kernels.cc)
target_link_libraries(barrier_step_kernels PRIVATE contactplan_sim benchmark::benchmark)

add_executable(conic_kernels conic_kernels.cc)
target_link_libraries(conic_kernels PRIVATE contactplan_opt benchmark::benchmark)
