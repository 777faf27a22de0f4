# bytewristctl: one source file per group of verbs, wired together in main.cpp.
file(GLOB ctl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bytewristctl/*.cpp)
add_executable(bytewristctl ${ctl_sources})
target_include_directories(bytewristctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bytewristctl)
target_link_libraries(bytewristctl PRIVATE bytewrist CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS bytewristctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# bytewrist-emu: virtual RobStride motors; shares the codec, nothing of the controller.
file(GLOB emu_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bytewrist-emu/*.cpp)
if(emu_sources)
  list(FILTER emu_sources EXCLUDE REGEX "/main\\.cpp$")
  add_library(bytewrist_emu STATIC ${emu_sources})
  target_include_directories(bytewrist_emu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bytewrist-emu)
  target_link_libraries(bytewrist_emu PUBLIC bytewrist spdlog::spdlog)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bytewrist-emu/main.cpp)
    add_executable(bytewrist-emu bytewrist-emu/main.cpp)
    target_link_libraries(bytewrist-emu PRIVATE bytewrist_emu CLI11::CLI11)
    install(TARGETS bytewrist-emu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()

# bytewrist-bench-loop: the daemon's loop timed on the socketpair double or a CAN interface (tools/perf).
if(TARGET bytewrist_emu)
  add_executable(bytewrist-bench-loop bench-loop/main.cpp)
  target_link_libraries(bytewrist-bench-loop PRIVATE bytewrist_emu CLI11::CLI11)
endif()

# libbytewrist-malloc-count.so: heap allocations per thread of a running program (LD_PRELOAD; tools/perf).
add_library(bytewrist-malloc-count SHARED bench-malloc-count/malloc_count.cpp)
target_compile_options(bytewrist-malloc-count PRIVATE -fno-builtin)
