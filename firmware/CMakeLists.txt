# Portable control core: header-only templates over the scalar type.
add_library(fuelpump_core INTERFACE)
target_include_directories(fuelpump_core INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/core/include
  ${CMAKE_CURRENT_SOURCE_DIR}/core/generated)
target_compile_features(fuelpump_core INTERFACE cxx_std_17)

# Per-target glue (startup, linker scripts, boards): cross builds only.
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(targets)
endif()
