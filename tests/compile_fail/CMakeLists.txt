# Each file here must fail to compile with the static_assert message named in its first line:
#   // expect: <regular expression>
# The target is excluded from the build; the test builds it and matches the compiler's output
# (the Eigen failtest / fmt compile-error-test pattern).
file(GLOB VITA_COMPILE_FAIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS VITA_COMPILE_FAIL_SOURCES)
  get_filename_component(name "${src}" NAME_WE)
  file(STRINGS "${src}" first LIMIT_COUNT 1)
  string(REGEX REPLACE "^// expect: " "" expected "${first}")
  add_executable(cf_${name} EXCLUDE_FROM_ALL "${src}")
  target_link_libraries(cf_${name} PRIVATE vita::vita)
  add_test(NAME "compile-fail: ${name}"
    COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target cf_${name})
  set_tests_properties("compile-fail: ${name}" PROPERTIES PASS_REGULAR_EXPRESSION "${expected}")
endforeach()
