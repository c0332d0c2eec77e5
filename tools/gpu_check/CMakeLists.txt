# vita_gpu_check: the CUDA path of the model and its training, run and measured (gpu_check.cpp).
#
# Two ways in:
#  - from vita's own build (add_subdirectory, VITA_BUILD_GPU_CHECK): links vita::torch and
#    registers the ctest of the script's CPU path;
#  - on its own, as scripts/gpu-check.sh configures it on a device machine: only LibTorch and the
#    header-only vita headers (the runner needs no Eigen, xtensor, OpenCV or other Debian package):
#      cmake -S tools/gpu_check -B build/gpu-check -DCMAKE_PREFIX_PATH=<torch.utils.cmake_prefix_path>
#    or, where LibTorch's CMake package cannot be configured (its CUDA toolkit checks), from the
#    files of a torch wheel alone:
#      cmake -S tools/gpu_check -B build/gpu-check -DVITA_GPU_CHECK_TORCH_DIR=<site-packages/torch>
#            [-DVITA_GPU_CHECK_CXX11_ABI=0|1] [-DVITA_GPU_CHECK_CUDA_INCLUDE=<dir of cuda_runtime_api.h>]
cmake_minimum_required(VERSION 3.20)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(vita_gpu_check LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  get_filename_component(_vita_root "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
  add_executable(vita_gpu_check gpu_check.cpp)
  target_include_directories(vita_gpu_check PRIVATE "${_vita_root}/include" "${_vita_root}/apps/vita")
  target_compile_definitions(vita_gpu_check PRIVATE VITA_WITH_TORCH=1)
  set(VITA_GPU_CHECK_TORCH_DIR "" CACHE PATH "a torch wheel's package folder: build from its files, without find_package(Torch)")
  if(VITA_GPU_CHECK_TORCH_DIR)
    set(VITA_GPU_CHECK_CXX11_ABI 1 CACHE STRING "the wheel's _GLIBCXX_USE_CXX11_ABI (torch.compiled_with_cxx11_abi())")
    set(VITA_GPU_CHECK_CUDA_INCLUDE "" CACHE PATH "folder of cuda_runtime_api.h (peak memory); empty: none")
    set(_lib "${VITA_GPU_CHECK_TORCH_DIR}/lib")
    target_include_directories(vita_gpu_check SYSTEM PRIVATE "${VITA_GPU_CHECK_TORCH_DIR}/include"
                               "${VITA_GPU_CHECK_TORCH_DIR}/include/torch/csrc/api/include")
    if(VITA_GPU_CHECK_CUDA_INCLUDE)
      target_include_directories(vita_gpu_check SYSTEM PRIVATE "${VITA_GPU_CHECK_CUDA_INCLUDE}")
    else()
      target_compile_definitions(vita_gpu_check PRIVATE VITA_GPU_CHECK_NO_CUDA_HEADERS=1)
    endif()
    target_compile_definitions(vita_gpu_check PRIVATE _GLIBCXX_USE_CXX11_ABI=${VITA_GPU_CHECK_CXX11_ABI})
    # libtorch_cuda registers the CUDA kernels from its static initialisers: link it even though
    # no symbol of it is named (--no-as-needed), as LibTorch's own CMake package does.
    set(_libs "${_lib}/libtorch.so" "${_lib}/libtorch_cpu.so" "${_lib}/libc10.so")
    foreach(_cuda_lib libtorch_cuda.so libc10_cuda.so)
      if(EXISTS "${_lib}/${_cuda_lib}")
        list(APPEND _libs "${_lib}/${_cuda_lib}")
      endif()
    endforeach()
    target_link_libraries(vita_gpu_check PRIVATE "-Wl,--no-as-needed" ${_libs} "-Wl,--as-needed" pthread)
    set_target_properties(vita_gpu_check PROPERTIES BUILD_RPATH "${_lib}")
  else()
    find_package(Torch REQUIRED)
    target_compile_options(vita_gpu_check PRIVATE ${TORCH_CXX_FLAGS})
    target_include_directories(vita_gpu_check SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
    target_link_libraries(vita_gpu_check PRIVATE ${TORCH_LIBRARIES})
  endif()
  target_compile_options(vita_gpu_check PRIVATE -Wall -Wextra)
  return()
endif()

# Inside vita's build.
add_executable(vita_gpu_check gpu_check.cpp)
target_include_directories(vita_gpu_check PRIVATE "${PROJECT_SOURCE_DIR}/apps/vita")  # launch.hpp: run_workers
target_link_libraries(vita_gpu_check PRIVATE vita::torch)
vita_project_target(vita_gpu_check)

if(VITA_BUILD_TESTS)
  # The script's CPU path: it runs the runner built here on the micro model (CUDA checks skipped
  # with their reason), then check_report.cmake reads the JSON.
  set(_out "${CMAKE_CURRENT_BINARY_DIR}/cpu-path")
  add_test(NAME "gpu-check: the script's CPU path runs every check on the micro model"
    COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/gpu-check.sh" --runner $<TARGET_FILE:vita_gpu_check> --quick
            --out "${_out}")
  add_test(NAME "gpu-check: the CPU path's JSON has every check, CUDA ones skipped with a reason, finite CPU figures"
    COMMAND ${CMAKE_COMMAND} -DREPORT=${_out}/gpu-check.json -DEXPECT_CUDA=OFF
            -P "${CMAKE_CURRENT_SOURCE_DIR}/check_report.cmake")
  set_tests_properties("gpu-check: the script's CPU path runs every check on the micro model" PROPERTIES
    TIMEOUT 300 FIXTURES_SETUP vita_gpu_check_report)
  # On a machine with a GPU the script passes --require-cuda: a LibTorch that sees none fails there.
  add_test(NAME "gpu-check: with --require-cuda, a machine without CUDA fails every check instead of skipping"
    COMMAND vita_gpu_check --out "${CMAKE_CURRENT_BINARY_DIR}/require-cuda" --model micro --warmup 1 --iterations 1
            --batches 1 --train-batch 1 --require-cuda 1)
  set_tests_properties("gpu-check: with --require-cuda, a machine without CUDA fails every check instead of skipping"
    PROPERTIES PASS_REGULAR_EXPRESSION "parity +failed +[0-9.]+ s +--require-cuda: no CUDA device")
  # Check 5's logic with 2 Gloo ranks on the CPU (on a device it is NCCL on 2+ GPUs); needs Gloo's
  # headers, as tests/distributed/ does.
  find_path(VITA_GLOO_INCLUDE_DIR gloo/context.h)
  if(VITA_GLOO_INCLUDE_DIR)
    add_test(NAME "gpu-check: the data-parallel check's 2 Gloo ranks take the step of 1 process"
      COMMAND vita_gpu_check --out "${CMAKE_CURRENT_BINARY_DIR}/gloo" --model micro --warmup 1 --iterations 1
              --batches 1 --train-batch 2 --data-parallel gloo)
    set_tests_properties("gpu-check: the data-parallel check's 2 Gloo ranks take the step of 1 process" PROPERTIES
      PASS_REGULAR_EXPRESSION "data_parallel +passed" FAIL_REGULAR_EXPRESSION "data_parallel +(failed|error)" TIMEOUT 300)
  endif()
  add_test(NAME "gpu-check: a bad runner option is named" COMMAND vita_gpu_check --out "${_out}-bad" --batches 1,0)
  set_tests_properties("gpu-check: a bad runner option is named" PROPERTIES
    PASS_REGULAR_EXPRESSION "argument '--batches' is '1,0'; expected positive integers")
  set_tests_properties("gpu-check: the CPU path's JSON has every check, CUDA ones skipped with a reason, finite CPU figures"
    PROPERTIES FIXTURES_REQUIRED vita_gpu_check_report)
endif()
