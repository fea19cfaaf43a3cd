# The rig's own model, one home for every program of the rig: the scenario files
# (fuel schedule, start, plant errors, metric windows), the plant errors applied to
# the plant's parameters, and the plant's side of the trace rows (plant.csv). Used
# by the simulator, the plant process, the engine controller and the HIL report.
find_package(tomlplusplus REQUIRED)

add_library(fuelpump_rig STATIC src/scenario.cpp)
target_include_directories(fuelpump_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The FuelCommand frame's flow range (hal/protocol messages.hpp) bounds every scenario flow.
target_link_libraries(fuelpump_rig PUBLIC fuelpump_plant fuelpump_hal_linux PRIVATE fuelpump_warnings tomlplusplus::tomlplusplus
  fuelpump_protocol)
target_compile_features(fuelpump_rig PUBLIC cxx_std_17)
# Default folder of the shipped scenarios for host builds; FUELPUMP_SCENARIO_DIR
# in the environment overrides it at run time.
target_compile_definitions(fuelpump_rig PRIVATE
  FUELPUMP_SCENARIO_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/tools/scenarios")
