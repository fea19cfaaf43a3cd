# Gain-design tool: discrete preview LQ servo, DARE by SDA (see README.md).
add_library(fuelpump_design STATIC
  src/linalg.cpp
  src/preview_design.cpp
  src/report.cpp
  src/cli.cpp)
target_include_directories(fuelpump_design PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fuelpump_design
  PUBLIC fuelpump_core Eigen3::Eigen
  PRIVATE fuelpump_warnings)

add_executable(fuelpump-design src/main.cpp)
target_link_libraries(fuelpump-design PRIVATE fuelpump_design fuelpump_warnings)

# Rewrites the checked-in firmware header from the default design. Runs from the
# repository root with a relative path, so the command recorded in the header is
# exactly the one tests/design expects (and no machine path lands in the file).
add_custom_target(regenerate-preview-gains
  COMMAND fuelpump-design --header firmware/core/generated/fuelpump_preview_gains_default.hpp
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Regenerating firmware/core/generated/fuelpump_preview_gains_default.hpp"
  VERBATIM)
