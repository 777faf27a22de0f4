find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests, one binary per module: each links its module and the named test helpers only.
bytewrist_test(kinematics SOURCES actuation_test.cpp forward_kinematics_test.cpp
  geometry_validation_test.cpp inverse_kinematics_test.cpp jacobian_test.cpp
  reference_table_test.cpp round_trip_test.cpp workspace_test.cpp)
bytewrist_test(robstride SOURCES addressing_test.cpp clamping_test.cpp faults_test.cpp
  frame_text_test.cpp malformed_frames_test.cpp models_test.cpp params_test.cpp
  round_trip_test.cpp scaling_test.cpp worked_frames_test.cpp)
bytewrist_test(control SOURCES controller_test.cpp daemon_state_test.cpp fault_policy_test.cpp
  shaping_test.cpp velocity_feedforward_test.cpp)
bytewrist_test(emu SOURCES emulated_motor_test.cpp emulator_test.cpp fault_injection_test.cpp
  motor_physics_test.cpp)
bytewrist_test(rt SOURCES schedule_test.cpp)
bytewrist_test(can SOURCES error_frame_test.cpp socketcan_bus_test.cpp socketpair_bus_test.cpp)
bytewrist_test(config SOURCES config_loader_test.cpp config_schema_test.cpp
  controller_settings_test.cpp)
bytewrist_test(ipc SOURCES client_test.cpp request_test.cpp server_test.cpp status_csv_test.cpp
  status_test.cpp)
bytewrist_test(loop SOURCES control_loop_test.cpp flight_recorder_test.cpp no_allocation_test.cpp
  seqlock_test.cpp HELPERS bytewrist_emu)
bytewrist_test(daemon SOURCES daemon_status_test.cpp startup_test.cpp HELPERS bytewrist_emu)

# The link check's manifest (tests/cli/test_links.sh): one line per test binary.
get_property(test_links GLOBAL PROPERTY BYTEWRIST_TEST_LINKS)
list(JOIN test_links "\n" test_links)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/test-links.txt CONTENT "${test_links}\n")

# Tests of whole programs (CLI contracts), run as processes.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script IN LISTS cli_tests)
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script})
  set_tests_properties(cli.${name} PROPERTIES LABELS "cli"
    ENVIRONMENT "BUILD=${PROJECT_BINARY_DIR};SRC=${PROJECT_SOURCE_DIR}")
endforeach()

# Tests that need a real vcan bus: each script runs inside tools/vcan-run (natively where the kernel
# has CAN, else in user-mode Linux). They run for real in CI.
# tests/vcan/quarantine.txt names the scripts that do not yet pass reliably, each with its reason;
# they stay registered but DISABLED, so every ctest run lists them as not run (never a silent skip).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/vcan/quarantine.txt quarantine REGEX "^[a-z0-9_]+")
list(TRANSFORM quarantine REPLACE " .*" "")
file(GLOB vcan_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vcan/*.sh)
foreach(script IN LISTS vcan_tests)
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME vcan.${name}
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run -- bash ${script})
  # One bus, one test at a time (natively they would share vcan0); other tests run beside them.
  # A plain system PATH: a version-manager shim for python3 costs seconds per call in user-mode Linux.
  set_tests_properties(vcan.${name} PROPERTIES LABELS "vcan" TIMEOUT 300 RESOURCE_LOCK vcan_bus
    ENVIRONMENT "BUILD=${PROJECT_BINARY_DIR};SRC=${PROJECT_SOURCE_DIR};PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin")
  if(name IN_LIST quarantine)
    set_tests_properties(vcan.${name} PROPERTIES DISABLED TRUE)
  endif()
endforeach()

# A probe of the SocketCAN transport for the vcan tests (it prints what the bus reports).
add_executable(can_probe system/can_probe.cpp)
target_link_libraries(can_probe PRIVATE bytewrist_can)
# The vcan tests' check of the bus traffic against the workspace limit (decodes a candump capture).
add_executable(bus_limit_check system/bus_limit_check.cpp)
target_link_libraries(bus_limit_check PRIVATE bytewrist_config bytewrist_control bytewrist_kinematics
  bytewrist_robstride)
