# Gain-design tool: discrete preview LQ servo, DARE by SDA (see README.md).
add_library(fuelpump_design STATIC
  src/linalg.cpp
  src/preview_design.cpp
  src/report.cpp
  src/cli.cpp
  src/fixed_gains.cpp)
target_include_directories(fuelpump_design PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# fuelpump_cli: the house parser (CLI11); PUBLIC, as callers of add_cli_options need it.
target_link_libraries(fuelpump_design
  PUBLIC fuelpump_core fuelpump_cli Eigen3::Eigen
  PRIVATE fuelpump_warnings)

add_executable(fuelpump-design src/main.cpp)
target_link_libraries(fuelpump-design PRIVATE fuelpump_design fuelpump_cli fuelpump_warnings)

# Rewrites the checked-in firmware headers from the default design: the float gains and
# the fixed-point build's raw integers with their Q formats. Runs from the repository
# root with relative paths, so the command recorded in each header is exactly the one
# tests/design expects (and no machine path lands in the files).
add_custom_target(regenerate-preview-gains
  COMMAND fuelpump-design --header firmware/core/generated/fuelpump_preview_gains_default.hpp
  COMMAND fuelpump-design --fixed-header firmware/core/generated/fuelpump_preview_gains_fixed_default.hpp
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Regenerating firmware/core/generated/fuelpump_preview_gains{,_fixed}_default.hpp"
  VERBATIM)
