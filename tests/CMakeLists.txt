find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of the pure cores and thin edges (no bus needed).
bytewrist_test(kinematics)
bytewrist_test(robstride)
bytewrist_test(can)
bytewrist_test(config)
bytewrist_test(control)
bytewrist_test(ipc)
bytewrist_test(daemon)
if(TARGET bytewrist_emu)
  bytewrist_test(emu DEPS bytewrist_emu)
endif()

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
if(TARGET bytewrist_can)
  add_executable(can_probe vcan/can_probe.cpp)
  target_link_libraries(can_probe PRIVATE bytewrist_can)
endif()
# The vcan tests' check of the bus traffic against the workspace limit (decodes a candump capture).
add_executable(bus_limit_check vcan/bus_limit_check.cpp)
target_link_libraries(bus_limit_check PRIVATE bytewrist_config bytewrist_control)
