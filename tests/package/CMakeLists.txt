# An outside project finds the installed vita with find_package(vita CONFIG REQUIRED) and builds.
add_test(NAME "package: find_package(vita) from an installed tree"
  COMMAND ${CMAKE_COMMAND}
    -DVITA_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DWITH_TORCH=${VITA_HAS_TORCH}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties("package: find_package(vita) from an installed tree" PROPERTIES TIMEOUT 900)
