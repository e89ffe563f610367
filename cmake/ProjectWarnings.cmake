# Warnings as errors on our own targets only (never on generated or system code).
function(orchard_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror
    -Wno-unused-parameter -Wno-missing-field-initializers)
endfunction()
