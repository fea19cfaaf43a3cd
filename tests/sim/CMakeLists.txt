# Tests of the simulator's scenario files, metrics and plot tool (label: sim).
add_executable(sim_tests scenario_test.cpp metrics_test.cpp)
target_link_libraries(sim_tests PRIVATE fuelpump_rig fuelpump_metrics fuelpump_warnings
  GTest::gtest GTest::gtest_main)
target_compile_definitions(sim_tests PRIVATE
  FUELPUMP_TEST_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/tools/scenarios")
gtest_discover_tests(sim_tests
  PROPERTIES LABELS sim
  DISCOVERY_TIMEOUT 30)

# Plot tool: a synthetic trace written by the C++ CSV writer, then plot_case.py on it.
add_executable(sim_write_synthetic_trace write_synthetic_trace.cpp)
target_link_libraries(sim_write_synthetic_trace PRIVATE fuelpump_metrics fuelpump_warnings)

# The Python that runs the plot must have matplotlib (Debian: python3-matplotlib).
# The first python3 on PATH may be another installation (pyenv, venv) without it,
# so look through PATH for one that imports it; FUELPUMP_PLOT_PYTHON overrides.
if(NOT FUELPUMP_PLOT_PYTHON)
  set(_fuelpump_path "$ENV{PATH}")
  string(REPLACE ":" ";" _fuelpump_path "${_fuelpump_path}")
  foreach(_dir IN LISTS _fuelpump_path)
    if(EXISTS "${_dir}/python3" AND NOT IS_DIRECTORY "${_dir}/python3")
      execute_process(COMMAND "${_dir}/python3" -c "import matplotlib, numpy"
        RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(FUELPUMP_PLOT_PYTHON "${_dir}/python3" CACHE FILEPATH
          "Python 3 with matplotlib, for tools/plot_case.py and its test")
        break()
      endif()
    endif()
  endforeach()
  if(NOT FUELPUMP_PLOT_PYTHON)
    message(WARNING "No python3 with matplotlib on PATH: the sim plot test will fail "
                    "(install python3-matplotlib or set FUELPUMP_PLOT_PYTHON)")
    set(FUELPUMP_PLOT_PYTHON python3)
  endif()
endif()

set(_plot_dir ${CMAKE_CURRENT_BINARY_DIR}/plot_test)
add_test(NAME sim.plot.write_synthetic_trace
  COMMAND sim_write_synthetic_trace ${_plot_dir})
set_tests_properties(sim.plot.write_synthetic_trace PROPERTIES
  LABELS sim FIXTURES_SETUP sim_synthetic_trace)
add_test(NAME sim.plot.plot_case
  COMMAND ${FUELPUMP_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_case.py
    --plot ${PROJECT_SOURCE_DIR}/tools/plot_case.py
    --scenario ${PROJECT_SOURCE_DIR}/tools/scenarios/case1.toml
    --workdir ${_plot_dir}
    ${_plot_dir}/synthetic_pasmc.csv ${_plot_dir}/synthetic_pi.csv)
set_tests_properties(sim.plot.plot_case PROPERTIES
  LABELS sim FIXTURES_REQUIRED sim_synthetic_trace TIMEOUT 120)

# Closed-loop targets of the paper's cases (label: closed_loop).
add_executable(closed_loop_tests test_closed_loop.cpp test_sim_cli.cpp test_closed_loop_fixed.cpp test_current_limit.cpp
  test_run_metrics.cpp test_trace_csv.cpp)
target_link_libraries(closed_loop_tests PRIVATE fuelpump_closed_loop fuelpump_warnings GTest::gtest_main)
target_compile_definitions(closed_loop_tests PRIVATE FUELPUMP_SIM_EXE="$<TARGET_FILE:fuelpump-sim>")
add_dependencies(closed_loop_tests fuelpump-sim)
gtest_discover_tests(closed_loop_tests PROPERTIES LABELS closed_loop DISCOVERY_TIMEOUT 30)

# The plant's accuracy guard: the production integrator against RK4 with 50
# substeps on the paper's cases (issue 14; labels plant and closed_loop).
add_executable(plant_accuracy_tests test_plant_accuracy.cpp)
target_link_libraries(plant_accuracy_tests PRIVATE fuelpump_closed_loop fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(plant_accuracy_tests PROPERTIES LABELS "plant;closed_loop" DISCOVERY_TIMEOUT 30)
