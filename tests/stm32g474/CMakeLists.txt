# STM32G474 target: host unit tests of the pure configuration functions (register
# values computed from physical parameters), checked against values worked out by hand
# from the RM0440 formulas. Nothing here touches a register.
set(STM32G474_TESTS
  test_pwm_config.cpp
  test_adc_config.cpp
  test_encoder_config.cpp
  test_fdcan_config.cpp
  test_iwdg_config.cpp
  test_gpio_config.cpp
  test_supervisor.cpp
  test_frame_ring.cpp
  test_drive_setup.cpp)
add_executable(fuelpump_stm32g474_tests ${STM32G474_TESTS})
target_include_directories(fuelpump_stm32g474_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/firmware/targets/stm32g474
  ${PROJECT_SOURCE_DIR}/hal/include)
target_link_libraries(fuelpump_stm32g474_tests PRIVATE fuelpump_core fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fuelpump_stm32g474_tests PROPERTIES LABELS stm32g474)
