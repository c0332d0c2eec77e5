# The test suite: one Catch2 main (tests/main.cpp) per test program.
#  - vita_tests:        every tests/<concern>/test_*.cpp except tests/nn/ (the backend-neutral core,
#                       typed over the Eigen and xtensor backends, plus the torch backend when present)
#  - vita_torch_tests:  tests/nn/test_*.cpp (the SAM2 / ViTA modules), only with LibTorch
# Test files are picked up by folder, so adding a test touches no CMake file.
find_package(Catch2 2 REQUIRED)
include(Catch)

# vita_add_test_files(<program> <prefix> SOURCES <files> [PER_CASE <files>] [PROPERTIES <props>])
# registers one CTest test per test file, "<prefix><folder>/<file stem>", which runs that file's
# test cases in one process (Catch2's -#, the file-name tag "[#<stem>]"; stems must be unique;
# hidden cases, tagged [.], are left to the scripts that run them by name),
# instead of one test per test case: every start of a test program costs 0.7–1 s (LibTorch's ~290
# libraries in Release, AddressSanitizer's set-up in the sanitized build), which was 430 of the
# 500 CPU seconds of the sanitized ctest and 300 of the 336 of the Release core tests when each of
# their ~500 test cases was a process. The files of PER_CASE get one test per test case
# (catch_discover_tests): tests/core/test_isa.cpp, whose cases exit with 77 when this CPU lacks
# their instruction set, so that CTest reports each such case as "Skipped".
function(vita_add_test_files program prefix)
  cmake_parse_arguments(arg "" "" "SOURCES;PER_CASE;PROPERTIES" ${ARGN})
  set(stems)
  foreach(source IN LISTS arg_SOURCES)
    get_filename_component(stem ${source} NAME_WE)
    if(stem IN_LIST stems)
      message(FATAL_ERROR "vita: two test files of ${program} are named ${stem}.cpp; the per-file tests "
                          "select cases by the file-name tag [#${stem}], so test file names must be unique")
    endif()
    list(APPEND stems ${stem})
    file(RELATIVE_PATH name ${CMAKE_CURRENT_SOURCE_DIR} ${source})
    string(REGEX REPLACE "\\.cpp$" "" name ${name})
    list(FIND arg_PER_CASE ${name}.cpp per_case)
    if(per_case GREATER -1)
      catch_discover_tests(${program} TEST_SPEC "-#" "[#${stem}]~[.]" TEST_PREFIX "${prefix}${name}: "
                           PROPERTIES ${arg_PROPERTIES})
    else()
      add_test(NAME "${prefix}${name}" COMMAND ${program} "-#" "[#${stem}]~[.]")
      set_tests_properties("${prefix}${name}" PROPERTIES ${arg_PROPERTIES})
    endif()
  endforeach()
endfunction()

set(VITA_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

file(GLOB VITA_CORE_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backend/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/loss/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/strategy/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/uncertainty/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fusion/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/metrics/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bev/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/synth/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/dataset/test_*.cpp  # vita/data/ (OpenCV): each file is guarded by VITA_WITH_OPENCV
  ${CMAKE_CURRENT_SOURCE_DIR}/train/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/corrupt/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cv/test_*.cpp)

# main.cpp defines CATCH_CONFIG_RUNNER before including Catch2, so it can use neither a precompiled
# header that already holds catch.hpp nor a unity batch that includes another test first.
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)

add_executable(vita_tests main.cpp ${VITA_CORE_TEST_SOURCES})
target_include_directories(vita_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(vita_tests PRIVATE VITA_TEST_DATA_DIR="${VITA_TEST_DATA_DIR}")
target_link_libraries(vita_tests PRIVATE vita::vita Catch2::Catch2)
if(VITA_HAS_TORCH)
  # The torch backend takes part in the typed tests; one precompiled header keeps the build time sane.
  target_link_libraries(vita_tests PRIVATE vita::torch)
  target_precompile_headers(vita_tests PRIVATE <torch/types.h> <catch2/catch.hpp>)
else()
  target_precompile_headers(vita_tests PRIVATE <catch2/catch.hpp>)
endif()
if(VITA_HAS_OPENCV)
  target_link_libraries(vita_tests PRIVATE vita::opencv)
endif()
# One translation unit per test folder (tests/loss/, tests/geometry/, ...): the files of a concern
# share their headers and most of their template instances (each loss on each backend), which one
# unit parses and instantiates once: a cold build of vita_tests took 373 instead of 630 CPU-s in
# Release and 411 instead of 711 in the sanitized Debug build (2 cores, 2026-12-22; docs/build-options.md).
# The files of a folder therefore share one namespace scope: their file-local names must differ.
foreach(source IN LISTS VITA_CORE_TEST_SOURCES)
  get_filename_component(folder ${source} DIRECTORY)
  get_filename_component(folder ${folder} NAME)
  set_source_files_properties(${source} PROPERTIES UNITY_GROUP ${folder})
endforeach()
set_target_properties(vita_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
vita_project_target(vita_tests)
# A test case that cannot run on this machine (an instruction-set copy the CPU lacks) makes its
# process exit with 77 (tests/support/isa.hpp), which CTest lists as "Skipped".
vita_add_test_files(vita_tests "core: " SOURCES ${VITA_CORE_TEST_SOURCES} PER_CASE core/test_isa.cpp
                    PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

if(VITA_HAS_TORCH)
  file(GLOB VITA_TORCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nn/test_*.cpp)
  if(VITA_TORCH_TEST_SOURCES)
    add_executable(vita_torch_tests main.cpp ${VITA_TORCH_TEST_SOURCES})
    target_include_directories(vita_torch_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(vita_torch_tests PRIVATE VITA_TEST_DATA_DIR="${VITA_TEST_DATA_DIR}")
    target_link_libraries(vita_torch_tests PRIVATE vita::torch Catch2::Catch2)
    target_precompile_headers(vita_torch_tests PRIVATE <torch/torch.h> <catch2/catch.hpp>)
    if(VITA_HAS_OPENCV)
      target_link_libraries(vita_torch_tests PRIVATE vita::opencv)  # the cv::Mat overloads of vita/nn
    endif()
    # Fewer, larger translation units: torch headers dominate the compile time.
    set_target_properties(vita_torch_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
    vita_project_target(vita_torch_tests)
    vita_add_test_files(vita_torch_tests "nn: " SOURCES ${VITA_TORCH_TEST_SOURCES} PROPERTIES TIMEOUT 900)
  endif()
endif()

# The data-parallel primitives: multi-process programs and their checks (tests/distributed/).
if(VITA_HAS_TORCH)
  add_subdirectory(distributed)
endif()

# Build-level checks: they compile rather than run, so one configuration needs them (the sanitized
# build of scripts/test.sh turns them off).
option(VITA_BUILD_CHECKS "Header self-containment, compile-fail and install-consumer tests" ON)
if(VITA_BUILD_CHECKS)
  # Every public header compiles on its own.
  add_subdirectory(headers)
  # An outside project consumes the installed package.
  add_subdirectory(package)
  # Every static_assert message has a compile-fail test.
  add_subdirectory(compile_fail)
endif()
