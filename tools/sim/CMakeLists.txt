# Closed-loop simulator: scenario files and metrics (the executable is built
# from main.cpp by its owner; it links fuelpump_scenario and fuelpump_metrics).
find_package(tomlplusplus REQUIRED)

add_library(fuelpump_scenario STATIC scenario.cpp)
target_include_directories(fuelpump_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The FuelCommand frame's flow range (hal/protocol messages.hpp) bounds every scenario flow.
target_link_libraries(fuelpump_scenario PRIVATE fuelpump_warnings tomlplusplus::tomlplusplus fuelpump_protocol)
target_compile_features(fuelpump_scenario PUBLIC cxx_std_17)
# Default folder of the shipped scenarios for host builds; FUELPUMP_SCENARIO_DIR
# in the environment overrides it at run time.
target_compile_definitions(fuelpump_scenario PRIVATE
  FUELPUMP_SCENARIO_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/tools/scenarios")

add_library(fuelpump_metrics STATIC metrics.cpp)
target_include_directories(fuelpump_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuelpump_metrics PUBLIC fuelpump_scenario PRIVATE fuelpump_warnings)
target_compile_features(fuelpump_metrics PUBLIC cxx_std_17)

# The closed loop in one process: float32 control core against the plant emulator.
add_library(fuelpump_closed_loop STATIC closed_loop.cpp)
target_include_directories(fuelpump_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
target_link_libraries(fuelpump_closed_loop
  PUBLIC fuelpump_core fuelpump_plant fuelpump_design fuelpump_metrics fuelpump_scenario
  PRIVATE fuelpump_app fuelpump_hal fuelpump_warnings)

add_executable(fuelpump-sim main.cpp)
target_link_libraries(fuelpump-sim PRIVATE fuelpump_closed_loop fuelpump_cli fuelpump_warnings)
