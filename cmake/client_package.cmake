# The C++ client as an installed library for programs outside this tree: libbytewrist_client.a,
# its headers under include/bytewrist/, and the CMake package `bytewrist`:
#   find_package(bytewrist CONFIG REQUIRED)
#   target_link_libraries(policy PRIVATE bytewrist::client)
# It is the ipc module's client and trajectory chunking (and the clock they read), compiled once
# more on their own: the package carries nothing of the daemon. examples/cpp-client uses it.
include(CMakePackageConfigHelpers)

add_library(bytewrist_client STATIC ${PROJECT_SOURCE_DIR}/src/ipc/client.cpp
  ${PROJECT_SOURCE_DIR}/src/ipc/socket_paths.cpp ${PROJECT_SOURCE_DIR}/src/ipc/trajectory_chunks.cpp
  ${PROJECT_SOURCE_DIR}/src/rt/clock.cpp)
set_target_properties(bytewrist_client PROPERTIES EXPORT_NAME client POSITION_INDEPENDENT_CODE ON)
target_include_directories(bytewrist_client
  PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/module-include/ipc>
         $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/module-include/base>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_BINARY_DIR}/module-include/rt)
target_link_libraries(bytewrist_client PUBLIC nlohmann_json::nlohmann_json)
target_compile_features(bytewrist_client PUBLIC cxx_std_20)

set(_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/bytewrist)
install(TARGETS bytewrist_client EXPORT bytewrist-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The public headers of the client and what they include, no other.
install(FILES include/bytewrist/ipc/client.hpp include/bytewrist/ipc/socket_paths.hpp
              include/bytewrist/ipc/trajectory_chunks.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bytewrist/ipc)
install(FILES include/bytewrist/base/expected.hpp include/bytewrist/base/timed_pose.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bytewrist/base)
install(EXPORT bytewrist-targets NAMESPACE bytewrist:: DESTINATION ${_package_dir})
configure_package_config_file(cmake/bytewrist-config.cmake.in
  ${PROJECT_BINARY_DIR}/package/bytewrist-config.cmake INSTALL_DESTINATION ${_package_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/bytewrist-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/bytewrist-config.cmake
              ${PROJECT_BINARY_DIR}/package/bytewrist-config-version.cmake
        DESTINATION ${_package_dir})
