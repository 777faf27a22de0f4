find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests, one binary per module: each links its module and the named test helpers only.
bytewrist_test(kinematics SOURCES actuation_test.cpp forward_kinematics_test.cpp
  geometry_validation_test.cpp inverse_kinematics_test.cpp jacobian_test.cpp paper_method_test.cpp
  linkage_test.cpp reference_table_test.cpp round_trip_test.cpp workspace_test.cpp)
bytewrist_test(robstride SOURCES addressing_test.cpp at_packet_test.cpp clamping_test.cpp
  faults_test.cpp interface_address_test.cpp
  frame_text_test.cpp malformed_frames_test.cpp models_test.cpp params_test.cpp
  position_field_test.cpp round_trip_test.cpp scaling_test.cpp turn_tracker_test.cpp
  worked_frames_test.cpp)
bytewrist_test(control SOURCES controller_test.cpp daemon_state_test.cpp fault_policy_test.cpp
  following_error_test.cpp gain_bounds_test.cpp setpoint_expiry_test.cpp shaping_test.cpp
  supervisor_test.cpp temperature_watch_test.cpp trajectory_queue_test.cpp trajectory_test.cpp
  velocity_feedforward_test.cpp
  velocity_scale_test.cpp)
bytewrist_test(emu SOURCES drive_modes_test.cpp emulated_motor_test.cpp emulator_test.cpp
  usb_module_link_test.cpp
  fault_injection_test.cpp loaded_motion_test.cpp motor_physics_test.cpp platform_load_test.cpp
  run_modes_test.cpp)
bytewrist_test(rt SOURCES schedule_test.cpp stop_signals_test.cpp thread_name_test.cpp)
bytewrist_test(can SOURCES error_frame_test.cpp socketcan_bus_test.cpp socketpair_bus_test.cpp
  usb_module_bus_test.cpp)
bytewrist_test(config SOURCES config_loader_test.cpp config_schema_test.cpp
  controller_settings_test.cpp gains_writer_test.cpp)
bytewrist_test(ipc SOURCES client_test.cpp request_test.cpp server_test.cpp socket_paths_test.cpp
  status_csv_test.cpp status_test.cpp trajectory_chunks_test.cpp)
bytewrist_test(loop SOURCES command_guard_loop_test.cpp control_loop_test.cpp dump_file_test.cpp
  flight_recorder_test.cpp no_allocation_test.cpp position_wrap_loop_test.cpp seqlock_test.cpp
  trajectory_exchange_test.cpp trajectory_loop_test.cpp HELPERS bytewrist_emu)
bytewrist_test(daemon SOURCES daemon_status_test.cpp dump_writer_test.cpp fault_archive_test.cpp
  request_handler_test.cpp request_heap_test.cpp startup_test.cpp status_fields_test.cpp
  thread_stack_test.cpp watchdog_rule_test.cpp HELPERS bytewrist_emu)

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

# The system tests: real processes on a real vcan bus (tests/system, pytest), inside tools/vcan-run
# (natively where the kernel has CAN, else in user-mode Linux). One ctest entry per test module, so
# the guest boots once per module; pytest -v names each test in the output, -rP shows what passing
# tests printed (the loop's overruns and misses, a fault a host stall explains). They run in CI.
# One bus, one entry at a time (natively they would share vcan0); other tests run beside them.
# Debian's interpreter and a plain system PATH: a version-manager shim for python3 costs seconds
# per call in user-mode Linux, and only Debian's python3 has python3-pytest and python3-yaml.
set(system_env "BUILD=${PROJECT_BINARY_DIR};SRC=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1"
  "PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin")
file(GLOB system_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/system/test_*.py)
list(REMOVE_ITEM system_tests ${CMAKE_CURRENT_SOURCE_DIR}/system/test_service.py
  ${CMAKE_CURRENT_SOURCE_DIR}/system/test_usb_adapter.py
  ${CMAKE_CURRENT_SOURCE_DIR}/system/test_view.py
  ${CMAKE_CURRENT_SOURCE_DIR}/system/test_bringup_usb.py
  ${CMAKE_CURRENT_SOURCE_DIR}/system/test_doctor_usb.py
  ${CMAKE_CURRENT_SOURCE_DIR}/system/test_install.py)
foreach(module IN LISTS system_tests)
  get_filename_component(name ${module} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${name})
  add_test(NAME system.${name}
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run -- /usr/bin/python3 -m pytest -v -rP
                   -p no:cacheprovider --rootdir=${CMAKE_CURRENT_SOURCE_DIR}/system
                   --basetemp=${PROJECT_BINARY_DIR}/system-test-${name} ${module})
  set_tests_properties(system.${name} PROPERTIES LABELS "vcan;system" TIMEOUT 900
    RESOURCE_LOCK vcan_bus ENVIRONMENT "${system_env}" FIXTURES_REQUIRED stall_budget)
endforeach()
# The kit excuses a `loop_stalled` only when its stall witness saw the guest stall too, and logs
# each excuse: the log starts empty with the run, and more excuses than the budget fail it.
set(stall_budget "$ENV{BYTEWRIST_STALL_BUDGET}")
if(stall_budget STREQUAL "")
  set(stall_budget 5)
endif()
add_test(NAME system.stall_log_reset
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/system/stall_budget.py reset)
add_test(NAME system.zz_stall_budget
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/system/stall_budget.py check
                 ${stall_budget})
set_tests_properties(system.stall_log_reset PROPERTIES LABELS "system" FIXTURES_SETUP stall_budget
  ENVIRONMENT "${system_env}")
set_tests_properties(system.zz_stall_budget PROPERTIES LABELS "system" FIXTURES_CLEANUP stall_budget
  ENVIRONMENT "${system_env}")
# The chain over the maker's USB-CAN module: the emulated module is a pseudo-terminal, which needs
# no CAN, so it runs natively on the host, beside the vcan tests; so do the bring-up verbs and
# the doctor over the module. The live view's browser test runs the same way (chromium inside
# user-mode Linux would be too slow to test anything).
foreach(name usb_adapter view bringup_usb doctor_usb)
  add_test(NAME system.${name}
           COMMAND /usr/bin/python3 -m pytest -v -rP -p no:cacheprovider
                   --rootdir=${CMAKE_CURRENT_SOURCE_DIR}/system
                   --basetemp=${PROJECT_BINARY_DIR}/system-test-${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/system/test_${name}.py)
  set_tests_properties(system.${name} PROPERTIES LABELS "system;usb" TIMEOUT 300
    ENVIRONMENT "${system_env}")
endforeach()
# The README's quick starts run as written, and docs/protocol.md's status table held to a live
# daemon's status: real processes over the emulated module's pseudo-terminal, natively, as above.
foreach(name readme_quickstarts docs_status_fields)
  add_test(NAME system.${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/system/${name}.sh)
  set_tests_properties(system.${name} PROPERTIES LABELS "system;usb" TIMEOUT 700
    ENVIRONMENT "${system_env}")
endforeach()

# Outside tools/vcan-run, root (debootstrap, chroot), on the service test's cached debootstrapped
# Debian: system.service boots its own user-mode Linux with systemd as PID 1 and this build's .deb
# installed; system.install puts the .deb and a source install each into a fresh runtime-only
# copy (chroot), and runs the .deb's programs on vcan in it (tools/vcan-run).
foreach(name service install)
  add_test(NAME system.${name}
           COMMAND /usr/bin/python3 -m pytest -v -rP -p no:cacheprovider
                   --rootdir=${CMAKE_CURRENT_SOURCE_DIR}/system
                   --basetemp=${PROJECT_BINARY_DIR}/system-test-${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/system/test_${name}.py)
  set_tests_properties(system.${name} PROPERTIES LABELS "vcan;system;service" TIMEOUT 1200
    RESOURCE_LOCK vcan_bus ENVIRONMENT "${system_env}" FIXTURES_REQUIRED stall_budget)
endforeach()
# The soak: bench/soak for 60 s at the shipped 500 Hz, SCHED_FIFO 80 and memory locked, streaming
# the circle; its bus part (bench/soak_run.py) starts the drives and the daemon with the
# system kit. Overruns, RSS and file descriptors must not grow against the run's own early samples.
# bench/soak calls tools/vcan-run itself: in this entry's guest vcan0 is up, so that runs natively.
add_test(NAME system.soak COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run -- ${PROJECT_SOURCE_DIR}/bench/soak
         60 --rate 500 --rt-priority 80 --build ${PROJECT_BINARY_DIR})
set_tests_properties(system.soak PROPERTIES LABELS "vcan;system" TIMEOUT 300 RESOURCE_LOCK vcan_bus
  ENVIRONMENT "${system_env}" FIXTURES_REQUIRED stall_budget)

# A probe of the SocketCAN transport for the system tests (it prints what the bus reports).
# The bus capture of the system kit: candump's log format at a cost a 500 Hz bus can afford.
add_executable(bus_capture system/bus_capture.cpp)

# The system kit's witness of a stall of the whole guest (a SCHED_FIFO 99 sleeper logging its own gaps).
add_executable(stall_witness system/stall_witness.cpp)

add_executable(can_probe system/can_probe.cpp)
target_link_libraries(can_probe PRIVATE bytewrist_can)
# Another controller's traffic on a shared bus (senders at a rate, in bursts).
add_executable(arm_traffic system/arm_traffic.cpp)
target_link_libraries(arm_traffic PRIVATE bytewrist_can)
# The system tests' check of the bus traffic against the workspace limit (decodes a candump capture).
add_executable(bus_limit_check system/bus_limit_check.cpp)
target_link_libraries(bus_limit_check PRIVATE bytewrist_config bytewrist_control bytewrist_kinematics
  bytewrist_robstride)

# The clients a program outside the tree installs (the CLI tests make them) drive the emulated
# wrist in system.clients.
set_tests_properties(cli.python_package PROPERTIES FIXTURES_SETUP python_venv)
set_tests_properties(cli.cpp_client_package PROPERTIES FIXTURES_SETUP cpp_client)
if(BYTEWRIST_SANITIZE)
  set_property(TEST cli.cpp_client_package APPEND PROPERTY ENVIRONMENT
               "SANITIZER_FLAGS=-fsanitize=address,undefined")
elseif(BYTEWRIST_TSAN)
  set_property(TEST cli.cpp_client_package APPEND PROPERTY ENVIRONMENT
               "SANITIZER_FLAGS=-fsanitize=thread")
endif()
set_tests_properties(system.clients PROPERTIES FIXTURES_REQUIRED "python_venv;cpp_client")
