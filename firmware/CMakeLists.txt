# Portable control core: header-only templates over the scalar type.
add_library(fuelpump_core INTERFACE)
target_include_directories(fuelpump_core INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/core/include
  ${CMAKE_CURRENT_SOURCE_DIR}/core/generated)
target_compile_features(fuelpump_core INTERFACE cxx_std_17)

# The application loop (bus frames <-> the core), portable; and the firmware
# process on the Linux HAL (host only).
add_library(fuelpump_app INTERFACE)
target_include_directories(fuelpump_app INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/app/include)
target_link_libraries(fuelpump_app INTERFACE fuelpump_core fuelpump_hal)
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(fuelpump-fw linux/fw_main.cpp)
  target_include_directories(fuelpump-fw PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/linux)
  target_link_libraries(fuelpump-fw PRIVATE fuelpump_app fuelpump_hal_linux fuelpump_rt fuelpump_warnings)
endif()

# Per-target glue (startup, linker scripts, boards): cross builds only.
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(targets)
endif()
