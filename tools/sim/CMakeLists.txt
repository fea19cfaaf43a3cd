# Closed-loop simulator: metrics, the closed loop and fuelpump-sim (the scenario
# files are the rig's model: plant_emulator/rig, target fuelpump_rig).
add_library(fuelpump_metrics STATIC metrics.cpp)
target_include_directories(fuelpump_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuelpump_metrics PUBLIC fuelpump_rig PRIVATE fuelpump_warnings)
target_compile_features(fuelpump_metrics PUBLIC cxx_std_17)

# The closed loop in one process: the firmware application against the plant emulator.
add_library(fuelpump_closed_loop STATIC closed_loop.cpp)
target_include_directories(fuelpump_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
target_link_libraries(fuelpump_closed_loop
  PUBLIC fuelpump_app fuelpump_core fuelpump_plant fuelpump_design fuelpump_metrics fuelpump_rig
  PRIVATE fuelpump_hal fuelpump_warnings)

add_executable(fuelpump-sim main.cpp)
target_link_libraries(fuelpump-sim PRIVATE fuelpump_closed_loop fuelpump_cli fuelpump_warnings)
