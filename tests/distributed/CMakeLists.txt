# The data-parallel primitives (include/vita/nn/distributed/, include/vita/train/shard.hpp is
# tested in tests/train/) on LibTorch's c10d with Gloo, over loopback:
#  - vita_distributed_tests: Catch2, one process (two Gloo ranks on two threads for the collectives)
#  - dist_worker: the multi-process program; the shell checks start it through the launcher of
#    apps/vita/launch.hpp with 1 and 2 ranks and compare, or kill / hang one rank.
# LibTorch links Gloo (Debian: libgloo0) but its c10d header needs Gloo's headers (libgloo-dev).
find_path(VITA_GLOO_INCLUDE_DIR gloo/context.h)
if(NOT VITA_GLOO_INCLUDE_DIR)
  message(STATUS "vita: Gloo's headers (gloo/context.h, Debian libgloo-dev) not found; distributed tests not built")
  return()
endif()
find_package(CLI11 REQUIRED)

add_executable(vita_distributed_tests ${PROJECT_SOURCE_DIR}/tests/main.cpp test_distributed.cpp)
target_include_directories(vita_distributed_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vita_distributed_tests PRIVATE vita::torch Catch2::Catch2)
vita_project_target(vita_distributed_tests)
catch_discover_tests(vita_distributed_tests TEST_PREFIX "distributed: " PROPERTIES TIMEOUT 300)

add_executable(dist_worker dist_worker.cpp)
target_include_directories(dist_worker PRIVATE ${PROJECT_SOURCE_DIR}/apps/vita)
target_link_libraries(dist_worker PRIVATE vita::torch CLI11::CLI11)
vita_project_target(dist_worker)

set(_worker $<TARGET_FILE:dist_worker>)
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME "distributed: 2 Gloo ranks take the same steps as 1 process with the global batch"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_equivalence.sh ${_worker} ${_work}/equivalence)
add_test(NAME "distributed: a killed rank makes the other fail within the timeout, naming it"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_failure.sh ${_worker} ${_work}/failure)
set_tests_properties(
  "distributed: 2 Gloo ranks take the same steps as 1 process with the global batch"
  "distributed: a killed rank makes the other fail within the timeout, naming it"
  PROPERTIES TIMEOUT 300)
add_test(NAME "distributed: a bad torchrun variable is named"
  COMMAND ${CMAKE_COMMAND} -E env RANK=x WORLD_SIZE=2 LOCAL_RANK=0 MASTER_ADDR=127.0.0.1 MASTER_PORT=29500
          ${_worker} train --out ${_work})
set_tests_properties("distributed: a bad torchrun variable is named" PROPERTIES
  PASS_REGULAR_EXPRESSION "environment variable 'RANK' is 'x'; expected an integer in \\[0, WORLD_SIZE = 2\\)")
