# fuelpump-bench-rig-inproc: the in-process figures of tools/bench-rig (issue 14).
add_executable(fuelpump-bench-rig-inproc bench_rig_main.cpp)
target_link_libraries(fuelpump-bench-rig-inproc PRIVATE fuelpump_closed_loop fuelpump_cli fuelpump_warnings)

# fuelpump-udp-pingpong: the UDP transport's lockstep ceiling on this host (two processes, one datagram in flight).
add_executable(fuelpump-udp-pingpong udp_pingpong_main.cpp)
target_link_libraries(fuelpump-udp-pingpong PRIVATE fuelpump_hal_linux fuelpump_rt fuelpump_cli fuelpump_warnings)

# fuelpump-pwm-echo: a firmware stand-in without a control law (answers every SensorFrame with PWM off), for
# timing the rig's own real-time loop at a PWM rate the firmware is not designed for (tools/bench-rig).
add_executable(fuelpump-pwm-echo pwm_echo_main.cpp)
target_link_libraries(fuelpump-pwm-echo PRIVATE fuelpump_hal_linux fuelpump_protocol fuelpump_rt fuelpump_cli fuelpump_warnings)
