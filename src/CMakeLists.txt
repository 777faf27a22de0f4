# The library, one module per folder: pure cores first (no I/O, no clocks, no logging), thin edges
# after. Each module names the modules it may use; nothing else is visible to it.
bytewrist_module(base HEADER_ONLY)
bytewrist_module(kinematics DEPS base LIBS Eigen3::Eigen
  SOURCES actuation.cpp errors.cpp geometry_validation.cpp jacobian.cpp kinematics.cpp
          linkage.cpp orientation.cpp workspace.cpp)
bytewrist_module(robstride DEPS base
  SOURCES at_packet.cpp decode.cpp encode.cpp faults.cpp frame_text.cpp interface_address.cpp
          drive_setup.cpp messages.cpp models.cpp params.cpp
          position_field.cpp scaling.cpp turn_tracker.cpp)
bytewrist_module(control DEPS base kinematics robstride
  SOURCES controller.cpp daemon_state.cpp fault_policy.cpp following_error.cpp gain_bounds.cpp
          setpoint_expiry.cpp shaping.cpp supervisor.cpp temperature_watch.cpp
  trajectory.cpp trajectory_queue.cpp velocity_scale.cpp)
bytewrist_module(emu DEPS base kinematics robstride
  SOURCES drive_modes.cpp emulated_motor.cpp emulator.cpp fault_injection.cpp loaded_motion.cpp
          usb_module_link.cpp
          motor_physics.cpp platform_load.cpp)

bytewrist_module(rt DEPS base LIBS Threads::Threads
  SOURCES clock.cpp schedule.cpp setup.cpp stop_signals.cpp thread_name.cpp)
bytewrist_module(can DEPS base rt robstride
  SOURCES error_frame.cpp fd_bus.cpp interface_lock.cpp names.cpp open_bus.cpp socketcan_bus.cpp socketpair_bus.cpp
          usb_module_bus.cpp)
bytewrist_module(config DEPS base kinematics robstride control LIBS yaml-cpp
  SOURCES gains_writer.cpp loader.cpp schema.cpp validation.cpp value_text.cpp
          yaml_reader.cpp)
bytewrist_module(ipc DEPS base rt LIBS nlohmann_json::nlohmann_json Threads::Threads
  SOURCES client.cpp reply.cpp request.cpp server.cpp socket_paths.cpp status_csv.cpp
          trajectory_chunks.cpp unix_listener.cpp)
bytewrist_module(loop DEPS base rt can robstride control config
  SOURCES assembly.cpp control_loop.cpp cycle_timer.cpp dump_file.cpp flight_recorder.cpp
          motor_link.cpp request_mailbox.cpp target_source.cpp trajectory_exchange.cpp)
bytewrist_module(daemon DEPS base rt can robstride control config ipc loop
  LIBS spdlog::spdlog PkgConfig::SYSTEMD Threads::Threads bytewrist_version
  SOURCES daemon.cpp dump_writer.cpp fault_archive.cpp interface_wait.cpp request_handler.cpp
          startup.cpp status.cpp thread_stack.cpp watchdog_rule.cpp)

# bytewristd: the control daemon, a small main over the daemon module.
add_executable(bytewristd bytewristd.cpp)
target_link_libraries(bytewristd PRIVATE bytewrist_daemon CLI11::CLI11)
install(TARGETS bytewristd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
