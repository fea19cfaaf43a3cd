# The HIL rig's own programs (the firmware and plant processes live with their code):
#   fuelpump-engine      plays the engine controller on the bus
#   fuelpump-hil-report  two processes' logs -> the trace CSV and metrics of fuelpump-sim
# The launcher is the script tools/hil.
add_executable(fuelpump-engine engine_main.cpp)
target_include_directories(fuelpump-engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuelpump-engine PRIVATE fuelpump_app fuelpump_hal_linux fuelpump_rig fuelpump_rt fuelpump_cli fuelpump_warnings)

add_executable(fuelpump-hil-report hil_report_main.cpp)
# The firmware's step log record (fuelpump/app/step_record.hpp) is read back here.
target_link_libraries(fuelpump-hil-report PRIVATE fuelpump_app fuelpump_closed_loop fuelpump_cli fuelpump_warnings)

add_executable(fuelpump-frame frame_main.cpp)
target_include_directories(fuelpump-frame PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuelpump-frame PRIVATE fuelpump_app fuelpump_hal fuelpump_cli fuelpump_warnings)
