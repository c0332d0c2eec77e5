# vita_project_target(<target>): warnings and sanitizers for the project's own programs and tests.
function(vita_project_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(VITA_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
