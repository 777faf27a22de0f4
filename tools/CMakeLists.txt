# The shipped programs besides bytewristd: small mains over the library's modules.

# bytewristctl: one source file per group of verbs, wired together in main.cpp.
add_executable(bytewristctl
  bytewristctl/bringup_reads.cpp bytewristctl/bringup_verbs.cpp bytewristctl/bus_session.cpp
  bytewristctl/bus_verbs.cpp bytewristctl/circle_path.cpp bytewristctl/config_verbs.cpp
  bytewristctl/decode_verb.cpp bytewristctl/default_paths.cpp bytewristctl/doctor_verb.cpp bytewristctl/kinematics_verbs.cpp
  bytewristctl/main.cpp bytewristctl/online_verbs.cpp bytewristctl/options_before_verb.cpp
  bytewristctl/trajectory_csv.cpp)
target_include_directories(bytewristctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bytewristctl)
target_link_libraries(bytewristctl PRIVATE bytewrist_config bytewrist_control bytewrist_kinematics bytewrist_rt
  bytewrist_robstride bytewrist_can bytewrist_ipc bytewrist_version CLI11::CLI11
  nlohmann_json::nlohmann_json)
install(TARGETS bytewristctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# bytewrist-emu: virtual RobStride motors over the emu module; shares the codec, nothing of the
# controller.
add_executable(bytewrist-emu bytewrist-emu/adapter_loop.cpp bytewrist-emu/drive_loop.cpp
  bytewrist-emu/drive_state_file.cpp bytewrist-emu/main.cpp)
target_link_libraries(bytewrist-emu PRIVATE bytewrist_emu bytewrist_config bytewrist_can
  bytewrist_rt bytewrist_version spdlog::spdlog CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS bytewrist-emu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
