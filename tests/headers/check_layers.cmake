# The include graph follows the layers of docs/index.md ("Layers"): a header of include/vita/ may
# include headers of its own module and of modules on a lower layer, never of a module on its own
# layer or above. The table in docs/index.md is the one statement of the layers; this script
# reads it, so the documentation and the check cannot disagree.
#
#   cmake -DVITA_SOURCE_DIR=<repository> -P check_layers.cmake
#
# A module is a folder of include/vita/ ("core/") or a file at its top ("config.hpp"). The script
# fails (and lists every offending include) when a header includes a module above or beside its
# own layer, or when a header's module, or an included one, is missing from the table.
cmake_minimum_required(VERSION 3.20)
if(NOT VITA_SOURCE_DIR)
  message(FATAL_ERROR "check_layers.cmake: pass -DVITA_SOURCE_DIR=<the vita repository>")
endif()

# The table: from the row "| layer | modules | ..." to the first line that is not a table row.
file(STRINGS "${VITA_SOURCE_DIR}/docs/index.md" doc_lines)
set(in_table OFF)
set(modules)
foreach(line IN LISTS doc_lines)
  if(line MATCHES "^\\| layer \\|")
    set(in_table ON)
  elseif(in_table AND NOT line MATCHES "^\\|")
    break()
  elseif(in_table AND line MATCHES "^\\| *([0-9]+) *\\|([^|]*)\\|")
    set(layer "${CMAKE_MATCH_1}")
    string(REGEX MATCHALL "`[a-z_0-9]+(/|\\.hpp)`" names "${CMAKE_MATCH_2}")
    foreach(name IN LISTS names)
      string(REGEX REPLACE "[`/]" "" name "${name}")
      list(APPEND modules "${name}")
      set(layer_of_${name} "${layer}")
    endforeach()
  endif()
endforeach()
list(LENGTH modules module_count)
if(module_count LESS 2)
  message(FATAL_ERROR "check_layers.cmake: no layer table (a row \"| layer | modules | ...\") in docs/index.md")
endif()

# "core" for vita/core/check.hpp, "config.hpp" for vita/config.hpp.
function(module_of path out)
  string(REGEX REPLACE "^vita/" "" rest "${path}")
  string(REGEX MATCH "^[^/]+" first "${rest}")
  set(${out} "${first}" PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE headers RELATIVE "${VITA_SOURCE_DIR}/include" "${VITA_SOURCE_DIR}/include/vita/*.hpp")
set(violations)
set(header_count 0)
foreach(header IN LISTS headers)
  math(EXPR header_count "${header_count} + 1")
  module_of("${header}" own)
  if(NOT DEFINED layer_of_${own})
    list(APPEND violations "${header}: its module '${own}' is in no layer of docs/index.md")
    continue()
  endif()
  file(STRINGS "${VITA_SOURCE_DIR}/include/${header}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]vita/")
  foreach(line IN LISTS includes)
    string(REGEX MATCH "vita/[^>\"]+" target "${line}")
    module_of("${target}" other)
    if(other STREQUAL own)
      continue()
    endif()
    if(NOT DEFINED layer_of_${other})
      list(APPEND violations "${header} includes <${target}>, whose module '${other}' is in no layer of docs/index.md")
    elseif(NOT layer_of_${other} LESS layer_of_${own})
      list(APPEND violations "${header} (layer ${layer_of_${own}}, ${own}) includes <${target}> (layer ${layer_of_${other}}, ${other}): a module may include only lower layers")
    endif()
  endforeach()
endforeach()

if(violations)
  list(LENGTH violations n)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "vita: ${n} include(s) against the layers of docs/index.md:\n  ${text}")
endif()
message(STATUS "vita: ${header_count} headers of ${module_count} modules follow the layers of docs/index.md")
