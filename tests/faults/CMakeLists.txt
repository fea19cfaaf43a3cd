# Faults and protection (issue 11): the fault table's detection, reaction and
# recovery in the closed loop, the fault layer of the plant, ride-through, five
# phases after an open phase, no false trips (label faults).
add_executable(fault_tests test_fault_detection.cpp test_five_phase.cpp test_no_false_trips.cpp test_ride_through.cpp test_fault_scenarios.cpp)
target_link_libraries(fault_tests PRIVATE fuelpump_closed_loop fuelpump_app fuelpump_warnings GTest::gtest_main)
gtest_discover_tests(fault_tests PROPERTIES LABELS faults DISCOVERY_TIMEOUT 30)

# The fault monitor inside the application on a fake board (hand-made samples).
add_executable(fault_monitor_tests test_fault_monitor.cpp test_hil_link_stop.cpp)
target_link_libraries(fault_monitor_tests PRIVATE fuelpump_app fuelpump_warnings GTest::gtest_main)
target_include_directories(fault_monitor_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/hil_rig)
gtest_discover_tests(fault_monitor_tests PROPERTIES LABELS faults)

# The figure docs/open_phase_currents.png: this writes the trace, tools/plot_open_phase.py draws it.
add_executable(fault_open_phase_trace write_open_phase_trace.cpp)
target_link_libraries(fault_open_phase_trace PRIVATE fuelpump_closed_loop fuelpump_app fuelpump_warnings)

# Over the HIL bus in lockstep (UDP), each fault scenario: run.csv and metrics.json
# bit for bit fuelpump-sim's, and on the firmware's bus log the detection (the first
# TelemetryFaults 0x303 with the fault's bit), the reaction and the recovery (the
# PwmCommand enable of every SensorFrame) equal to the in-process run
# (hil_fault_check.cpp, hil_fault_lockstep.sh). A stopped drive answers every
# SensorFrame with its PWM off, and fuelpump-fw logs that answer too.
add_executable(hil_fault_check hil_fault_check.cpp)
target_include_directories(hil_fault_check PRIVATE ${PROJECT_SOURCE_DIR}/tools/sim)
target_link_libraries(hil_fault_check PRIVATE fuelpump_closed_loop fuelpump_app fuelpump_hal_linux fuelpump_cli fuelpump_warnings)
set(fault_port 16200)  # 17 rows: 16200-16360 (the ports 15320-15410 below are taken)
set(sc ${PROJECT_SOURCE_DIR}/tools/scenarios)
set(tc ${CMAKE_CURRENT_SOURCE_DIR}/scenarios)
# One row per fault of the README table that a scenario can inject (the table's
# detection time as the limit; arith: the firmware core's, fuelpump-sim's alike).
# Fields after the 7th go to hil_fault_lockstep.sh as they are: --max-mean-err-pct X,
# the HIL run's mean flow error over the scenario's window at most X (open phase: from
# 50 ms after the fault, issue 11's <= 1 %); --overspeed-rpm N, the firmware's trip
# (the plant cannot reach 9000 rpm: the onset is the rotor passing N, in process).
#     name                  scenario                              bit    reaction recovery max_detect_ms arith [options]
foreach(row
    "overcurrent;${tc}/faults_overcurrent.toml;0x4;stop;latched;0.05;float"
    "current_offset;${sc}/faults_current_offset.toml;0x800;stop;latched;0.45;float"
    "current_stuck;${tc}/faults_current_stuck.toml;0x800;stop;latched;2.05;float"
    "bus_dropout;${tc}/faults_bus_dropout.toml;0x8;stop;self;0.05;float"
    "bus_over;${tc}/faults_bus_over.toml;0x10;stop;self;0.05;float"
    "bus_normal_under;${sc}/faults_bus_normal_under.toml;0x8000;carry_on;none;0.5;float"
    "bus_normal_over;${tc}/faults_bus_normal_over.toml;0x8000;carry_on;none;0.5;float"
    "bus_abnormal_under;${tc}/faults_bus_abnormal_under.toml;0x8000;carry_on;none;0.5;float"
    "bus_abnormal_over;${tc}/faults_bus_abnormal_over.toml;0x8000;carry_on;none;0.5;float"
    "angle_frozen;${tc}/faults_angle_frozen.toml;0x1000;stop;latched;1.45;float"
    "angle_noise;${tc}/faults_angle_noise.toml;0x1000;stop;latched;0.20;float"
    "flowmeter_stuck;${sc}/faults_flowmeter_stuck.toml;0x2000;carry_on;none;10.45;float"
    "flowmeter_bias;${tc}/faults_flowmeter_bias.toml;0x2000;carry_on;none;22.95;float"
    "flowmeter_range;${tc}/faults_flowmeter_range.toml;0x2000;carry_on;none;0.45;float"
    "open_phase;${sc}/faults_open_phase.toml;0x4000;carry_on;none;3.95;float;--max-mean-err-pct;1.0"
    "open_phase_fixed;${sc}/faults_open_phase.toml;0x4000;carry_on;none;3.95;fixed;--max-mean-err-pct;1.0"
    "overspeed;${tc}/faults_overspeed.toml;0x20;stop;latched;0.05;float;--overspeed-rpm;4500")
  list(GET row 0 name)
  list(GET row 1 scenario)
  list(GET row 2 bit)
  list(GET row 3 reaction)
  list(GET row 4 recovery)
  list(GET row 5 max_ms)
  list(GET row 6 arith)
  set(extra "")
  list(LENGTH row fields)
  if(fields GREATER 7)
    list(SUBLIST row 7 -1 extra)
  endif()
  add_test(NAME faults.hil_lockstep_${name}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_fault_lockstep.sh ${PROJECT_SOURCE_DIR}/tools/hil
            $<TARGET_FILE_DIR:fuelpump-sim> $<TARGET_FILE:hil_fault_check> ${CMAKE_CURRENT_BINARY_DIR}/hil_${name}
            ${fault_port} ${scenario} ${bit} ${reaction} ${recovery} ${max_ms} --arith ${arith} ${extra})
  set_tests_properties(faults.hil_lockstep_${name} PROPERTIES LABELS "faults;hil" TIMEOUT 120 RESOURCE_LOCK hil_udp_ports)
  math(EXPR fault_port "${fault_port} + 10")
endforeach()

# The Linux firmware's watchdog: a control loop hung on SensorFrame 2000
# (fuelpump-fw --test-hang-at-frame) is noticed within --watchdog-ms 100; the PWM
# off reaches the plant (a bus tap and the plant's own log), fuelpump-fw ends with 5.
add_executable(pwm_answers pwm_answers.cpp)
target_link_libraries(pwm_answers PRIVATE fuelpump_hal_linux fuelpump_protocol fuelpump_warnings)
add_test(NAME faults.fw_watchdog_hung_loop
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fw_watchdog.sh $<TARGET_FILE_DIR:fuelpump-sim> $<TARGET_FILE:pwm_answers>
          ${CMAKE_CURRENT_BINARY_DIR}/fw_watchdog 15320 2000 100)
set_tests_properties(faults.fw_watchdog_hung_loop PROPERTIES LABELS "faults;hil" TIMEOUT 60 RESOURCE_LOCK hil_udp_ports)

# In real time (the plant on its wall-clock schedule, SCHED_FIFO as tools/hil runs
# it): the current-sensor offset raised on the bus and the drive held stopped. The
# limit is 5 ms of simulated time (the table's 0.45 ms counts the frames the
# firmware sees; in real time it may miss some).
# Label rt_host, not in the default suite (the presets exclude it, as `budget`): on a
# host that does not keep real time the check judges the host, not the drive. On this
# 2-core VM the plant misses 13-39 % of its deadlines in this run and skips 260-509
# of 4001 periods; in about one run in seven (idle host) the stale samples trip
# the drive on overcurrent and open phase (fault word 0x4004) before the offset is
# injected, and the check fails. Run it with `ctest --test-dir build/host -L rt_host`.
add_test(NAME faults.hil_realtime_current_offset
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_fault_realtime.sh ${PROJECT_SOURCE_DIR}/tools/hil
          $<TARGET_FILE_DIR:fuelpump-sim> $<TARGET_FILE:hil_fault_check> ${CMAKE_CURRENT_BINARY_DIR}/hil_rt_current_offset
          15330 ${PROJECT_SOURCE_DIR}/tools/scenarios/faults_current_offset.toml 0x800 stop latched 5)
set_tests_properties(faults.hil_realtime_current_offset PROPERTIES LABELS "faults;hil;rt_host" TIMEOUT 120 RESOURCE_LOCK hil_udp_ports)

# On the emulated MCU (the Cortex-M4F FIL image under QEMU, tools/fil-run, lockstep):
# the current-sensor offset, checked as over HIL above (bit for bit fuelpump-sim,
# detection, TelemetryFaults, reaction, recovery); a 50 ms run (the serial link
# moves one SensorFrame in about 15 ms of wall clock: the 0.2 s scenario took 140 s
# on a loaded machine).
if(TARGET fuelpump_pil_target)
  set(fil_elf ${CMAKE_BINARY_DIR}/pil-target/fil/fuelpump-fil-m4f.elf)
  add_test(NAME faults.fil_lockstep_current_offset
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_fault_lockstep.sh ${PROJECT_SOURCE_DIR}/tools/fil-run
            $<TARGET_FILE_DIR:fuelpump-sim> $<TARGET_FILE:hil_fault_check> ${CMAKE_CURRENT_BINARY_DIR}/fil_current_offset
            15400 ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/faults_current_offset_short.toml 0x800 stop latched 0.45 --elf ${fil_elf})
  set_tests_properties(faults.fil_lockstep_current_offset PROPERTIES LABELS "faults;fil" TIMEOUT 200
    FIXTURES_REQUIRED pil.build RESOURCE_LOCK fil_qemu)
  # Five phases on the emulated MCU in fixed point: phase a1 opens at 0.02 s on the
  # fixed-point FIL image (fuelpump-fil-m4f-fixed.elf, tools/fil-run --arith fixed):
  # run.csv and metrics.json bit for bit fuelpump-sim --arith fixed, detection within
  # the table's 3.95 ms, TelemetryFaults raised, the PWM never off (60 ms run, as above).
  add_test(NAME faults.fil_lockstep_open_phase_fixed
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_fault_lockstep.sh ${PROJECT_SOURCE_DIR}/tools/fil-run
            $<TARGET_FILE_DIR:fuelpump-sim> $<TARGET_FILE:hil_fault_check> ${CMAKE_CURRENT_BINARY_DIR}/fil_open_phase_fixed
            15420 ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/faults_open_phase_short.toml 0x4000 carry_on none 3.95
            --arith fixed --elf ${CMAKE_BINARY_DIR}/pil-target/fil/fuelpump-fil-m4f-fixed.elf)
  set_tests_properties(faults.fil_lockstep_open_phase_fixed PROPERTIES LABELS "faults;fil" TIMEOUT 420
    FIXTURES_REQUIRED pil.build RESOURCE_LOCK fil_qemu)
  # The emulated MCU's watchdog: the test-only image hangs on SensorFrame 400
  # (firmware/targets/qemu_mps2/CMakeLists.txt); NMI -> PWM off -> MCU reset.
  add_test(NAME faults.fil_watchdog_hung_loop
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fil_watchdog.sh $<TARGET_FILE_DIR:fuelpump-sim> $<TARGET_FILE:pwm_answers>
            ${CMAKE_BINARY_DIR}/pil-target/fil/fuelpump-fil-m4f-hang.elf ${CMAKE_CURRENT_BINARY_DIR}/fil_watchdog
            15410 400 ${PROJECT_SOURCE_DIR}/tools/scenarios/case3.toml)
  set_tests_properties(faults.fil_watchdog_hung_loop PROPERTIES LABELS "faults;fil" TIMEOUT 120
    FIXTURES_REQUIRED pil.build RESOURCE_LOCK fil_qemu)
endif()
