# The Python module `vita` (docs/python.md): one extension, vita._vita, built as ONE unity
# translation unit from the binding files of python/src/ (one per C++ module), and the pure-Python
# package python/vita/ around it. The build tree's ${CMAKE_BINARY_DIR}/python/ is an importable
# copy of the package (PYTHONPATH=build/release/python), which tests/python/ use.
#
# The interpreter must be the one whose `torch` is LibTorch's own (Debian's python3-torch for
# libtorch-dev): the tensors cross the boundary as at::Tensor through torch's libtorch_python.

# The interpreter: one that imports torch (a user's pyenv or venv often lacks it; then Debian's).
set(vita_python_candidates ${Python3_EXECUTABLE})
if(NOT Python3_EXECUTABLE)
  find_program(VITA_PATH_PYTHON NAMES python3)
  set(vita_python_candidates ${VITA_PATH_PYTHON} /usr/bin/python3)
endif()
set(vita_python "")
foreach(candidate IN LISTS vita_python_candidates)
  if(candidate AND NOT vita_python)
    execute_process(COMMAND ${candidate} -c "import torch, numpy" RESULT_VARIABLE missing OUTPUT_QUIET ERROR_QUIET)
    if(missing EQUAL 0)
      set(vita_python ${candidate})
    endif()
  endif()
endforeach()
if(NOT vita_python)
  vita_python_unavailable("no python3 that imports torch and numpy (Debian: python3-torch python3-numpy)")
  return()
endif()
set(Python3_EXECUTABLE ${vita_python} CACHE FILEPATH "The interpreter of the vita Python module" FORCE)
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
find_library(VITA_TORCH_PYTHON_LIBRARY torch_python HINTS ${TORCH_INSTALL_PREFIX}/lib)
if(NOT Python3_Development.Module_FOUND OR NOT pybind11_FOUND OR NOT VITA_TORCH_PYTHON_LIBRARY)
  vita_python_unavailable("needs python3-dev, pybind11-dev and libtorch_python (python3-torch)")
  return()
endif()
message(STATUS "vita: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

# The docstrings, generated from the doc comments of the headers the bindings expose.
set(vita_doc_headers
  loss/focal.hpp loss/tversky.hpp loss/pdt.hpp loss/smooth_l1.hpp loss/ssi_depth.hpp loss/bce.hpp loss/reduction.hpp
  strategy/independent.hpp strategy/wta.hpp strategy/relaxed_wta.hpp strategy/amcl.hpp strategy/weighting.hpp
  strategy/schedule/constant.hpp strategy/schedule/exponential.hpp strategy/schedule/linear.hpp
  uncertainty/variance.hpp uncertainty/stddev.hpp uncertainty/entropy.hpp uncertainty/moments.hpp
  uncertainty/normalization.hpp uncertainty/confidence.hpp
  fusion/conservative_product.hpp fusion/min_of_factors.hpp fusion/semantic_only.hpp fusion/weighted_geometric_mean.hpp
  pipeline/postprocess.hpp metrics/confusion.hpp metrics/pr_curve.hpp
  geometry/pseudo_labels.hpp geometry/depth_kind.hpp geometry/plane_fit.hpp)
list(TRANSFORM vita_doc_headers PREPEND ${PROJECT_SOURCE_DIR}/include/vita/)
set(vita_docstrings ${CMAKE_CURRENT_BINARY_DIR}/generated/vita_python/docstrings.hpp)
add_custom_command(OUTPUT ${vita_docstrings}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/docstrings.py
          --root ${PROJECT_SOURCE_DIR}/include/vita --output ${vita_docstrings} ${vita_doc_headers}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/docstrings.py ${vita_doc_headers}
  COMMENT "vita: docstrings from the doc comments" VERBATIM)

file(GLOB vita_binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(vita_python MODULE NO_EXTRAS ${vita_binding_sources} ${vita_docstrings})
target_include_directories(vita_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(vita_python PRIVATE vita::torch ${VITA_TORCH_PYTHON_LIBRARY})
if(VITA_HAS_OPENCV)
  target_link_libraries(vita_python PRIVATE vita::opencv)  # vita.data (the readers decode with OpenCV)
endif()
vita_project_target(vita_python)
# One translation unit: LibTorch's and pybind11's headers are parsed once (docs/python.md: the cost);
# the model's bindings (<torch/torch.h>, the SAM2 port) are a second, which compiles beside it.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/model.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(vita_python PROPERTIES OUTPUT_NAME _vita UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/vita)
# The package beside the extension (copied at every build), so that the build tree imports as is.
file(GLOB_RECURSE vita_package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vita/*.py
  ${CMAKE_CURRENT_SOURCE_DIR}/vita/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/vita/py.typed)
set(vita_package_copies)
set(vita_package_commands)
foreach(file IN LISTS vita_package_files)
  file(RELATIVE_PATH relative ${CMAKE_CURRENT_SOURCE_DIR} ${file})
  list(APPEND vita_package_copies ${CMAKE_BINARY_DIR}/python/${relative})
  list(APPEND vita_package_commands COMMAND ${CMAKE_COMMAND} -E copy_if_different ${file} ${CMAKE_BINARY_DIR}/python/${relative})
endforeach()
add_custom_command(OUTPUT ${vita_package_copies} ${vita_package_commands}
  DEPENDS ${vita_package_files} COMMENT "vita: the Python package into the build tree" VERBATIM)
add_custom_target(vita_python_package DEPENDS ${vita_package_copies})
add_dependencies(vita_python vita_python_package)

# The C++ side of tests/python/test_reference.py: the same templates called from C++ on the same inputs.
if(VITA_BUILD_TESTS)
  add_executable(vita_python_reference ${PROJECT_SOURCE_DIR}/tests/python/reference.cpp)
  target_link_libraries(vita_python_reference PRIVATE vita::torch)
  vita_project_target(vita_python_reference)
  set_target_properties(vita_python_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
