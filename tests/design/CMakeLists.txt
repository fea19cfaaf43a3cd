# Tests of the gain-design tool (tools/design). Label: design.
add_executable(fuelpump_design_tests
  test_linalg.cpp
  test_preview_design.cpp
  test_generated_header.cpp
  test_generated_fixed_header.cpp
  test_cli.cpp
  test_fixed_gains.cpp)
target_link_libraries(fuelpump_design_tests PRIVATE fuelpump_design GTest::gtest_main fuelpump_warnings)
target_compile_definitions(fuelpump_design_tests PRIVATE
  FUELPUMP_GENERATED_HEADER_PATH="${PROJECT_SOURCE_DIR}/firmware/core/generated/fuelpump_preview_gains_default.hpp"
  FUELPUMP_GENERATED_FIXED_HEADER_PATH="${PROJECT_SOURCE_DIR}/firmware/core/generated/fuelpump_preview_gains_fixed_default.hpp"
  FUELPUMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(fuelpump_design_tests PROPERTIES LABELS design)

# The executable: exit status 2 on bad arguments, JSON output parseable.
set(_run_cli ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
function(fuelpump_design_cli_test name args rc)
  add_test(NAME design.cli.${name}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fuelpump-design> "-DARGS=${args}"
            -DEXPECT_RC=${rc} ${ARGN} -P ${_run_cli})
  set_tests_properties(design.cli.${name} PROPERTIES LABELS design)
endfunction()
fuelpump_design_cli_test(defaults_print_figures "" 0
  "-DEXPECT_STDOUT=Riccati residual.*SDA iterations: [0-9]+.*closed-loop eigenvalues")
fuelpump_design_cli_test(help_names_sda "--help" 0 "-DEXPECT_STDOUT=structure-preserving")
fuelpump_design_cli_test(json_is_parseable "--json" 0 -DJSON=ON)
# the fixed-point build's gains: table, eigenvalues exact | quantised, and in the JSON
fuelpump_design_cli_test(fixed_prints_quantised_eigenvalues "--fixed" 0
  "-DEXPECT_STDOUT=Fz.1..1. +-2908706.93 +9 .*closed-loop eigenvalues of A~ . B~ F0, exact . with the quantised.*max eigenvalue shift [0-9.e-]+, spectral radius 0[.][0-9]+ .stable., gains saturated: 0")
fuelpump_design_cli_test(fixed_json_is_parseable "--fixed|--json" 0 -DJSON=ON
  "-DEXPECT_STDOUT=.fixed.: ..max_eigenvalue_shift.: [0-9]")
fuelpump_design_cli_test(bandwidth_check "--bandwidth-check" 0 "-DEXPECT_STDOUT=f_n = .*zeta")
fuelpump_design_cli_test(unknown_option_exits_2 "--bogus" 2 "-DEXPECT_STDERR=not expected: --bogus")
# The slow loop's physical range (100 Hz .. 20 kHz), on the command line and in a
# config file: a bad argument (2), not a design failure (1).
fuelpump_design_cli_test(slow_hz_out_of_range_exits_2 "--slow-hz|1e-300" 2
  "-DEXPECT_STDERR=--slow-hz: '1e-300' is outside \\[100, 20000\\]")
fuelpump_design_cli_test(slow_hz_above_range_exits_2 "--slow-hz=20001" 2
  "-DEXPECT_STDERR=--slow-hz: '20001' is outside \\[100, 20000\\]")
fuelpump_design_cli_test(slow_hz_in_config_out_of_range_exits_2
  "--config|${CMAKE_CURRENT_SOURCE_DIR}/slow_hz_out_of_range.cfg" 2
  "-DEXPECT_STDERR=slow_hz_out_of_range.cfg:2: slow_hz: slow-loop rate 1e-300 Hz is outside")
fuelpump_design_cli_test(config_not_a_file_exits_2 "--config|${CMAKE_CURRENT_SOURCE_DIR}" 2
  "-DEXPECT_STDERR=--config: .* is not a regular file")
fuelpump_design_cli_test(bad_weight_exits_2 "--r|0,1" 2 "-DEXPECT_STDERR=positive definite")
fuelpump_design_cli_test(undetectable_exits_2 "--qe|1e4,0" 2 "-DEXPECT_STDERR=not detectable")
fuelpump_design_cli_test(preview_too_long_exits_2 "--preview-ms|17" 2
  "-DEXPECT_STDERR=kMaxPreviewSteps")
fuelpump_design_cli_test(ill_conditioned_header_refused
  "--r|1e-20,1e-24|--header|${CMAKE_CURRENT_BINARY_DIR}/refused.hpp" 1
  "-DEXPECT_STDERR=not writing")
