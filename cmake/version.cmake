# bytewrist/version.hpp: the version, the git commit and the build type every program prints for
# --version and the daemon reports in status. Written at build time (the commit changes without a
# reconfigure), and only when its text changes, so a build with nothing new recompiles nothing.
set(BYTEWRIST_VERSION_INCLUDE ${PROJECT_BINARY_DIR}/version-include)
set(_version_header ${BYTEWRIST_VERSION_INCLUDE}/bytewrist/version.hpp)
add_custom_target(bytewrist_version_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${_version_header}
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${_version_header}
  COMMENT "" VERBATIM)
add_library(bytewrist_version INTERFACE)
target_include_directories(bytewrist_version INTERFACE ${BYTEWRIST_VERSION_INCLUDE})
add_dependencies(bytewrist_version bytewrist_version_header)
