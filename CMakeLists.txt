cmake_minimum_required(VERSION 3.20)
project(vita VERSION 0.1.0 DESCRIPTION "Reliable traversability estimation from a single RGB image" LANGUAGES CXX)

# ---------------------------------------------------------------------------------------------
# Options (tests, benchmarks, examples and install default to ON only when vita is top level).
# ---------------------------------------------------------------------------------------------
if(CMAKE_VERSION VERSION_LESS 3.21)
  string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" PROJECT_IS_TOP_LEVEL)
endif()
option(VITA_BUILD_TESTS "Build the Catch2 test suite" ${PROJECT_IS_TOP_LEVEL})
option(VITA_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(VITA_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(VITA_BUILD_APPS "Build the vita command-line program" ${PROJECT_IS_TOP_LEVEL})
option(VITA_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})
set(VITA_WITH_TORCH AUTO CACHE STRING "Build the LibTorch backend and model (AUTO, ON, OFF)")
set_property(CACHE VITA_WITH_TORCH PROPERTY STRINGS AUTO ON OFF)
set(VITA_WITH_OPENCV AUTO CACHE STRING "Build image I/O and visualisation (AUTO, ON, OFF)")
set_property(CACHE VITA_WITH_OPENCV PROPERTY STRINGS AUTO ON OFF)
if(PROJECT_IS_TOP_LEVEL)
  set(vita_python_default AUTO)
else()
  set(vita_python_default OFF)
endif()
set(VITA_PYTHON ${vita_python_default} CACHE STRING "Build the Python module vita (python/; AUTO, ON, OFF; needs LibTorch)")
set_property(CACHE VITA_PYTHON PROPERTY STRINGS AUTO ON OFF)
option(VITA_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VITA_BUILD_FUZZ "Build the libFuzzer targets of fuzz/ (needs clang and libFuzzer)" OFF)
option(VITA_BUILD_GPU_CHECK "Build tools/gpu_check (with LibTorch) and test scripts/gpu-check.sh's CPU path" ${PROJECT_IS_TOP_LEVEL})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(vitaWarnings)

# ---------------------------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(xtl REQUIRED)
find_package(xtensor REQUIRED)

set(VITA_HAS_TORCH OFF)
if(NOT VITA_WITH_TORCH STREQUAL "OFF")
  if(VITA_WITH_TORCH STREQUAL "ON")
    find_package(Torch REQUIRED)
  else()
    find_package(Torch QUIET)
  endif()
  if(Torch_FOUND)
    set(VITA_HAS_TORCH ON)
  endif()
endif()

set(VITA_HAS_OPENCV OFF)
if(NOT VITA_WITH_OPENCV STREQUAL "OFF")
  if(VITA_WITH_OPENCV STREQUAL "ON")
    find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  else()
    find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
  endif()
  if(OpenCV_FOUND)
    set(VITA_HAS_OPENCV ON)
  endif()
endif()
message(STATUS "vita ${PROJECT_VERSION}: LibTorch backend ${VITA_HAS_TORCH}, OpenCV ${VITA_HAS_OPENCV}")

# ---------------------------------------------------------------------------------------------
# Targets
# ---------------------------------------------------------------------------------------------
add_library(vita INTERFACE)
add_library(vita::vita ALIAS vita)
target_include_directories(vita INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vita INTERFACE cxx_std_17)
target_link_libraries(vita INTERFACE Eigen3::Eigen xtensor)
set_target_properties(vita PROPERTIES EXPORT_NAME vita)
set(VITA_EXPORTED_TARGETS vita)

if(VITA_HAS_TORCH)
  # LibTorch's imported target carries no INTERFACE include for some distributions: add it here.
  add_library(vita_torch INTERFACE)
  add_library(vita::torch ALIAS vita_torch)
  target_link_libraries(vita_torch INTERFACE vita "${TORCH_LIBRARIES}")
  target_include_directories(vita_torch INTERFACE ${TORCH_INCLUDE_DIRS})
  target_compile_definitions(vita_torch INTERFACE VITA_WITH_TORCH=1)
  set_target_properties(vita_torch PROPERTIES EXPORT_NAME torch)
  list(APPEND VITA_EXPORTED_TARGETS vita_torch)
endif()

if(VITA_HAS_OPENCV)
  add_library(vita_opencv INTERFACE)
  add_library(vita::opencv ALIAS vita_opencv)
  target_link_libraries(vita_opencv INTERFACE vita ${OpenCV_LIBS})
  target_include_directories(vita_opencv INTERFACE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(vita_opencv INTERFACE VITA_WITH_OPENCV=1)
  # vita/data/ reads class maps, manifests and cache settings as JSON (header-only nlohmann_json).
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(vita_opencv INTERFACE nlohmann_json::nlohmann_json)
  set_target_properties(vita_opencv PROPERTIES EXPORT_NAME opencv)
  list(APPEND VITA_EXPORTED_TARGETS vita_opencv)
endif()

# ---------------------------------------------------------------------------------------------
# Install and export: find_package(vita CONFIG REQUIRED [COMPONENTS torch opencv])
# ---------------------------------------------------------------------------------------------
if(VITA_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/vita DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # Class remaps by name (vita/data/class_remap.hpp), e.g. the paper's GOOSE remap.
  install(DIRECTORY data/remaps DESTINATION ${CMAKE_INSTALL_DATADIR}/vita)
  install(TARGETS ${VITA_EXPORTED_TARGETS} EXPORT vitaTargets)
  install(EXPORT vitaTargets NAMESPACE vita:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vita)
  configure_package_config_file(cmake/vitaConfig.cmake.in
    ${PROJECT_BINARY_DIR}/vitaConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vita)
  # Header-only: any architecture may consume it.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/vitaConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/vitaConfig.cmake ${PROJECT_BINARY_DIR}/vitaConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vita)
endif()

if(VITA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VITA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(VITA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VITA_BUILD_APPS)
  add_subdirectory(apps/vita)
endif()
if(VITA_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
# vita_python_unavailable(<why>): AUTO skips the Python module, ON stops the configuration.
function(vita_python_unavailable why)
  if(VITA_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "vita: VITA_PYTHON=ON but the Python module cannot be built: ${why}")
  endif()
  message(STATUS "vita: no Python module: ${why}")
endfunction()
if(NOT VITA_PYTHON STREQUAL "OFF")
  if(VITA_HAS_TORCH)
    add_subdirectory(python)
  else()
    vita_python_unavailable("needs LibTorch")
  endif()
endif()
if(VITA_BUILD_GPU_CHECK AND VITA_HAS_TORCH)
  add_subdirectory(tools/gpu_check)
endif()
