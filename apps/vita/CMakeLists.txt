# The `vita` command-line program: one subcommand per apps/vita/cmd_<name>.cpp, which registers
# itself (registry.hpp) and is listed in commands.hpp. The program itself holds no command and
# links neither OpenCV nor LibTorch: the commands form modules, one per set of dependencies, that it
# loads (dlopen) only when a command line names one of theirs, so that `vita --version`, `vita
# --help` and a usage error start in milliseconds (docs/performance.md, "Start-up"):
#   vita-opencv-commands.so  cmd_*.cpp but cmd_torch_*.cpp  vita::opencv (image I/O)
#   vita-torch-commands.so   cmd_torch_*.cpp                 vita::torch and vita::opencv (with LibTorch)
# The modules lie at the same path relative to the program in the build tree (bin/../lib/vita) as
# installed; the program exports its symbols so that they share its registry of commands and its
# argv (the re-execution of `vita train --nproc-per-node`).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
if(NOT VITA_HAS_OPENCV)
  message(STATUS "vita: the command-line program needs OpenCV (image I/O); not built")
  return()
endif()
find_package(Threads REQUIRED)
add_executable(vita_cli main.cpp)
set_target_properties(vita_cli PROPERTIES OUTPUT_NAME vita RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
  ENABLE_EXPORTS ON)
target_include_directories(vita_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vita_cli PRIVATE vita::vita CLI11::CLI11 ${CMAKE_DL_LIBS})
vita_project_target(vita_cli)
if(VITA_INSTALL)
  install(TARGETS vita_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
file(RELATIVE_PATH _vita_module_dir ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/vita)
get_filename_component(_vita_module_build_dir ${PROJECT_BINARY_DIR}/bin/${_vita_module_dir} ABSOLUTE)

# vita_command_module(<target> <file name> <module> SOURCES <cmd_*.cpp>... LINK <targets>...): the
# module <file name>.so of the commands that commands.hpp lists as module::<module>, which the
# program finds through VITA_APP_<MODULE>_MODULE and which building the program builds.
function(vita_command_module target file_name module)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "" "SOURCES;LINK")
  add_library(${target} MODULE ${arg_SOURCES})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${file_name} PREFIX "" SUFFIX ".so"
    LIBRARY_OUTPUT_DIRECTORY ${_vita_module_build_dir})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Three commands per translation unit: each unit compiles the header-only library code it uses
  # (the ViTA model, SAM2, training, evaluation) at -O2 once for all three, and parses LibTorch's
  # headers once (13 s): a cold build of the torch module took 125 instead of 288 CPU-s, the OpenCV
  # module 51 instead of 75 (docs/build-options.md). The files of a batch share one namespace
  # scope: their file-local names (the registrar of each command, registry.hpp) must differ.
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 3)
  # `vita data check` and `vita eval --dataset goose:…` find the shipped class remaps
  # (data/remaps) of an uninstalled build here.
  target_compile_definitions(${target} PRIVATE VITA_APP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${target} PRIVATE ${arg_LINK} CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
  vita_project_target(${target})
  string(TOUPPER ${module} _module)
  target_compile_definitions(vita_cli PRIVATE VITA_APP_${_module}_MODULE="${_vita_module_dir}/${file_name}.so")
  add_dependencies(vita_cli ${target})
  if(VITA_INSTALL)
    install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/vita)
  endif()
endfunction()

file(GLOB VITA_APP_OPENCV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
list(FILTER VITA_APP_OPENCV_SOURCES EXCLUDE REGEX "cmd_torch_")
vita_command_module(vita_opencv_commands vita-opencv-commands opencv SOURCES ${VITA_APP_OPENCV_SOURCES}
                    LINK vita::opencv)
if(VITA_HAS_TORCH)
  file(GLOB VITA_APP_TORCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_torch_*.cpp)
  vita_command_module(vita_torch_commands vita-torch-commands torch SOURCES ${VITA_APP_TORCH_SOURCES}
                      LINK vita::torch vita::opencv)
  # `vita sam2 --config <file>` reads official SAM2 YAML configs when yaml-cpp is installed
  # (0.7 names its target yaml-cpp, 0.8 yaml-cpp::yaml-cpp).
  find_package(yaml-cpp QUIET)
  if(TARGET yaml-cpp::yaml-cpp)
    target_link_libraries(vita_torch_commands PRIVATE yaml-cpp::yaml-cpp)
    target_compile_definitions(vita_torch_commands PRIVATE VITA_APP_WITH_YAML=1)
    set(_vita_cli_yaml 1)
  elseif(TARGET yaml-cpp)
    target_link_libraries(vita_torch_commands PRIVATE yaml-cpp)
    target_compile_definitions(vita_torch_commands PRIVATE VITA_APP_WITH_YAML=1)
    set(_vita_cli_yaml 1)
  endif()
endif()

# End-to-end runs of the program: every subcommand answers --help; usage errors exit with status 2
# and one line (test/usage_errors.sh); a small synthetic dataset is rendered and evaluated, its
# evaluation table asserted within a tolerance (test/check_synth_evaluation.py); and the batch
# pseudo-labeller labels its training split (twice: the second run must skip every image it
# already labelled) and skips or stops on failing images (test/on_error.sh); the corruption suite
# writes its layout, skips it on a second run and gives the same bytes for one and two threads
# (test/check_corrupt.sh).
if(VITA_BUILD_TESTS)
  set(_cli $<TARGET_FILE:vita_cli>)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/cli-test)
  add_test(NAME "cli: every subcommand has --help"
    COMMAND bash -c "set -e; ${_cli} --help; for c in corrupt data 'data check' map pseudo-labels synth $<$<BOOL:${VITA_HAS_TORCH}>:sam2> $<$<BOOL:${VITA_HAS_TORCH}>:model> $<$<BOOL:${VITA_HAS_TORCH}>:infer> $<$<BOOL:${VITA_HAS_TORCH}>:train> $<$<BOOL:${VITA_HAS_TORCH}>:eval> $<$<BOOL:${VITA_HAS_TORCH}>:diversity>; do ${_cli} $c --help > /dev/null; done")
  # OpenCV and LibTorch are loaded by the commands that need them only (docs/performance.md, "Start-up")
  add_test(NAME "cli: the program loads OpenCV and LibTorch only for a command that needs them"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/loads_modules.sh ${_cli} ${_work}-loads $<BOOL:${VITA_HAS_TORCH}>)
  add_test(NAME "cli: usage errors exit with status 2 and one line on stderr"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/usage_errors.sh ${_cli} ${_work}-usage
            $<BOOL:${VITA_HAS_TORCH}> $<BOOL:${_vita_cli_yaml}>)
  add_test(NAME "cli: synth renders and evaluates a small dataset"
    COMMAND bash -c "set -e; rm -rf ${_work}; ${_cli} synth --out ${_work}/synth --scenes 6 --size 64 --seed 1 --evaluate; test -s ${_work}/synth/manifest.json; test -s ${_work}/synth/contact_sheet.png; python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/check_synth_evaluation.py ${_work}/synth/evaluation.json")
  add_test(NAME "cli: pseudo-labels labels the synthetic training split, resumably"
    COMMAND bash -c "set -e; d=${_work}/synth/train; ${_cli} pseudo-labels --depth $d/depth --labels $d/labels --class-map ${_work}/synth/classes.json --depth-kind inverse_depth --images $d/images --out ${_work}/pl --preview; n=$(ls ${_work}/pl | grep -c slope); test $n -gt 0; ${_cli} pseudo-labels --depth $d/depth --labels $d/labels --class-map ${_work}/synth/classes.json --depth-kind inverse_depth --out ${_work}/pl 2>&1 | tee ${_work}/second.log; grep -q ': 0 labelled' ${_work}/second.log")
  set_tests_properties("cli: pseudo-labels labels the synthetic training split, resumably" PROPERTIES
    DEPENDS "cli: synth renders and evaluates a small dataset")
  # vita data check validates every split of the synthetic dataset and prints its statistics; a corrupt
  # image in a copy of a split fails with status 1 and an error naming the file.
  add_test(NAME "cli: data check validates a dataset and names a corrupt file"
    COMMAND bash -c "set -e; ${_cli} data check --dataset synth --root ${_work}/synth --need-depth > ${_work}/check.log; grep -q 'split train: ' ${_work}/check.log; grep -q 'positive rate over labelled pixels' ${_work}/check.log; rm -rf ${_work}/broken; mkdir -p ${_work}/broken; cp -r ${_work}/synth/train/images ${_work}/broken/images; cp -r ${_work}/synth/train/labels ${_work}/broken/labels; f=$(ls ${_work}/broken/images | head -1); echo garbage > ${_work}/broken/images/$f; set +e; ${_cli} data check --dataset folder --root ${_work}/broken --labels ${_work}/synth/classes.json 2> ${_work}/broken.err; rc=$?; set -e; test $rc -eq 1; grep -q \"broken/images/$f\" ${_work}/broken.err")
  set_tests_properties("cli: data check validates a dataset and names a corrupt file" PROPERTIES
    DEPENDS "cli: synth renders and evaluates a small dataset")
  if(VITA_HAS_TORCH)
    add_test(NAME "cli: train and eval end to end, resume after a stop and after SIGKILL, broken data named"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/train_eval.sh ${_cli} ${_work}-train)
    set_tests_properties("cli: train and eval end to end, resume after a stop and after SIGKILL, broken data named"
      PROPERTIES TIMEOUT 900 ENVIRONMENT OPENBLAS_NUM_THREADS=1)
    # Killed right after each checkpoint write (an LD_PRELOAD shim of rename(2)), a run resumes.
    add_library(vita_test_kill_at_rename MODULE test/kill_at_rename.cpp)
    target_link_libraries(vita_test_kill_at_rename PRIVATE ${CMAKE_DL_LIBS})
    add_dependencies(vita_cli vita_test_kill_at_rename)
    add_test(NAME "cli: train killed right after each checkpoint write resumes to the same last.pt and best.pt"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/checkpoint_kill.sh ${_cli} $<TARGET_FILE:vita_test_kill_at_rename>
              ${_work}-kill)
    set_tests_properties("cli: train killed right after each checkpoint write resumes to the same last.pt and best.pt"
      PROPERTIES TIMEOUT 300 ENVIRONMENT OPENBLAS_NUM_THREADS=1)
    add_test(NAME "cli: eval writes one Table II report over a GOOSE tree, a folder and their corrupted copies"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/eval_datasets.sh ${_cli} ${_work}-datasets)
    set_tests_properties("cli: eval writes one Table II report over a GOOSE tree, a folder and their corrupted copies"
      PROPERTIES TIMEOUT 600 ENVIRONMENT OPENBLAS_NUM_THREADS=1)
  endif()
  if(VITA_HAS_TORCH AND _vita_cli_yaml)
    add_test(NAME "cli: sam2 pretrain writes an official checkpoint and config, same bytes per seed, resumes after SIGINT"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/sam2_pretrain.sh ${_cli} ${_work}-pretrain
              ${PROJECT_SOURCE_DIR}/examples/ablations/sam2-micro.yaml)
    set_tests_properties("cli: sam2 pretrain writes an official checkpoint and config, same bytes per seed, resumes after SIGINT"
      PROPERTIES TIMEOUT 600 ENVIRONMENT OPENBLAS_NUM_THREADS=1)
  endif()
  # vita sam2 encode / predict on a checkpoint saved by python3-torch, checked against the library
  # by vita_torch_tests' hidden case [sam2_cli] (test/sam2_cli.sh; 77 = no torch in /usr/bin/python3)
  if(VITA_HAS_TORCH AND TARGET vita_torch_tests)
    add_test(NAME "cli: sam2 encode and predict write what the library computes from the checkpoint"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/sam2_cli.sh ${_cli} $<TARGET_FILE:vita_torch_tests>
              ${_work}-sam2 ${PROJECT_SOURCE_DIR}/tests/data/sam2)
    set_tests_properties("cli: sam2 encode and predict write what the library computes from the checkpoint"
      PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT OPENBLAS_NUM_THREADS=1)
  endif()
  # vita synth --sequence renders a drive with its true grid; vita map maps its evaluation labels on
  # that grid and must reach IoU >= 0.98 over the observed cells (evaluation.json), and writes the
  # Nav2 files and pictures; a pose file with a line too short fails with status 1 naming the line.
  add_test(NAME "cli: synth --sequence and map: the true labels' map matches the true grid"
    COMMAND bash -c "set -e; w=${_work}-map; rm -rf $w; ${_cli} synth --out $w/seq --sequence 6 --step 0.8 --size 96 --seed 11 --biome dry_grassland; ${_cli} map --frames $w/seq --labels $w/seq/eval --truth $w/seq/truth --out $w/map; for f in map.pgm map.yaml map.png comparison.png layers/T.npy layers/count.npy; do test -s $w/map/$f; done; python3 -c \"import json,sys; b=json.load(open('$w/map/evaluation.json'))['bins'][-1]; print(b); sys.exit(0 if b['iou'] >= 0.98 and b['tp'] > 1000 else 1)\"; head -3 $w/seq/poses.txt > $w/short.txt; echo '1.0 2 3' >> $w/short.txt; set +e; ${_cli} map --frames $w/seq --labels $w/seq/eval --poses $w/short.txt --out $w/bad 2> $w/bad.err; rc=$?; set -e; test $rc -eq 1; grep -q 'line 4' $w/bad.err")
  add_test(NAME "cli: pseudo-labels --on-error skip counts images by cause, stop names the file"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/on_error.sh ${_cli} ${_work}-on-error)
  add_test(NAME "cli: corrupt writes the ImageNet-C layout, resumably and the same for any thread count"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/check_corrupt.sh ${_cli} ${_work}-corrupt)
endif()
