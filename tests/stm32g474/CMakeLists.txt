# STM32G474 target: host unit tests of the pure configuration functions (register
# values computed from physical parameters), checked against values worked out by hand
# from the RM0440 formulas; and of the board glue under the one application
# (stm32g4_app_board.cpp) on register fakes: host arrays stand in for the register
# blocks, whose base addresses the glue takes as parameters.
set(STM32G474_TESTS
  test_pwm_config.cpp
  test_adc_config.cpp
  test_encoder_config.cpp
  test_fdcan_config.cpp
  test_iwdg_config.cpp
  test_gpio_config.cpp
  test_frame_ring.cpp
  test_drive_setup.cpp
  test_app_board.cpp)
add_executable(fuelpump_stm32g474_tests ${STM32G474_TESTS}
  ${PROJECT_SOURCE_DIR}/firmware/targets/stm32g474/stm32g4_app_board.cpp)
target_include_directories(fuelpump_stm32g474_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/firmware/targets/stm32g474
  ${PROJECT_SOURCE_DIR}/hal/include)
target_link_libraries(fuelpump_stm32g474_tests PRIVATE fuelpump_app fuelpump_protocol fuelpump_core fuelpump_warnings
  GTest::gtest_main)
gtest_discover_tests(fuelpump_stm32g474_tests PROPERTIES LABELS stm32g474)
