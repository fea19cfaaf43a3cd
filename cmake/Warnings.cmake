# Warnings every target of ours builds clean with.
add_library(fuelpump_warnings INTERFACE)
target_compile_options(fuelpump_warnings INTERFACE
  -Wall -Wextra -Wconversion -Wsign-conversion -Wdouble-promotion -Wshadow -Wpedantic)
