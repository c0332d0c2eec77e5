# libFuzzer targets for every reader of untrusted bytes (docs/fuzzing.md): one fuzz_<reader>.cpp
# each, built with -fsanitize=fuzzer,address,undefined. Only these translation units are built (the
# library is header-only); scripts/fuzz.sh configures a build/fuzz tree of them alone:
#   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DVITA_BUILD_FUZZ=ON \
#         -DVITA_BUILD_TESTS=OFF -DVITA_BUILD_BENCH=OFF -DVITA_BUILD_EXAMPLES=OFF -DVITA_BUILD_APPS=OFF
# Targets that need OpenCV, LibTorch or yaml-cpp are left out (with a message) when it is missing.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VITA_BUILD_FUZZ needs clang and libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(Debian: apt-get install clang libfuzzer-14-dev)")
endif()
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
check_cxx_source_compiles([=[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]=] VITA_HAS_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
if(NOT VITA_HAS_LIBFUZZER)
  message(FATAL_ERROR "VITA_BUILD_FUZZ: ${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer "
                      "(Debian: apt-get install libfuzzer-${CMAKE_CXX_COMPILER_VERSION_MAJOR}-dev)")
endif()

set(VITA_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
set(VITA_FUZZ_TARGETS "")
# vita_fuzz_target(<name> <libraries>...): fuzz/<name>.cpp as the program <name>.
function(vita_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${VITA_FUZZ_FLAGS} -Wall -Wextra)
  target_link_options(${name} PRIVATE ${VITA_FUZZ_FLAGS})
  set(VITA_FUZZ_TARGETS ${VITA_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

vita_fuzz_target(fuzz_npy vita::vita)
if(VITA_HAS_OPENCV)
  vita_fuzz_target(fuzz_image vita::opencv)
  vita_fuzz_target(fuzz_data_json vita::opencv)
else()
  message(STATUS "vita fuzz: no OpenCV, fuzz_image and fuzz_data_json are not built")
endif()
if(VITA_HAS_TORCH)
  vita_fuzz_target(fuzz_checkpoint vita::torch)
  vita_fuzz_target(fuzz_unpickler vita::torch)
  find_package(yaml-cpp QUIET)
  find_package(CLI11 QUIET)
  set(_yaml "")
  if(TARGET yaml-cpp::yaml-cpp)
    set(_yaml yaml-cpp::yaml-cpp)
  elseif(TARGET yaml-cpp)
    set(_yaml yaml-cpp)
  endif()
  if(_yaml)
    foreach(name fuzz_model_config fuzz_sam2_config)
      vita_fuzz_target(${name} vita::torch ${_yaml})
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/apps/vita)
      target_compile_definitions(${name} PRIVATE VITA_APP_WITH_YAML=1)
    endforeach()
  else()
    message(STATUS "vita fuzz: no yaml-cpp, fuzz_model_config and fuzz_sam2_config are not built")
  endif()
else()
  message(STATUS "vita fuzz: no LibTorch, fuzz_checkpoint, fuzz_unpickler and the config targets are not built")
endif()
message(STATUS "vita fuzz targets: ${VITA_FUZZ_TARGETS}")

# The bad-input table (docs/bad-input.md): a plain program, with the same sanitizers, that needs
# every reader, so it is built only where all of them are.
if(TARGET fuzz_image AND TARGET fuzz_sam2_config)
  add_executable(bad_inputs bad_inputs.cpp)
  target_link_libraries(bad_inputs PRIVATE vita::opencv vita::torch ${_yaml})
  target_include_directories(bad_inputs PRIVATE ${PROJECT_SOURCE_DIR}/apps/vita)
  target_compile_definitions(bad_inputs PRIVATE VITA_APP_WITH_YAML=1)
  # -O0: one large translation unit that runs once; optimising it would triple its build time.
  target_compile_options(bad_inputs PRIVATE -O0 -fsanitize=address,undefined -fno-sanitize-recover=all -g -Wall -Wextra)
  target_link_options(bad_inputs PRIVATE -fsanitize=address,undefined)
  message(STATUS "vita fuzz: bad_inputs (the table of docs/bad-input.md)")
endif()
