# Control-core unit tests: one file per header of firmware/core.
set(FIRMWARE_TESTS
  test_scalar_math.cpp
  test_vsd.cpp
  test_observer.cpp
  test_flow_map.cpp
  test_field_weakening.cpp
  test_reference.cpp
  test_controllers.cpp)
add_executable(fuelpump_firmware_tests ${FIRMWARE_TESTS})
target_link_libraries(fuelpump_firmware_tests PRIVATE fuelpump_core fuelpump_warnings Eigen3::Eigen GTest::gtest_main)
gtest_discover_tests(fuelpump_firmware_tests PROPERTIES LABELS firmware)
