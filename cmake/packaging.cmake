# The Debian package: `cpack -G DEB` in the build directory writes bytewrist_<version>_<arch>.deb with
# the layout of cmake/install.cmake under /usr (and /etc/bytewrist). Library dependencies come from
# dpkg-shlibdeps on the binaries; the maintainer scripts create the service user and /run/bytewrist.
set(CPACK_PACKAGE_NAME bytewrist)
set(CPACK_PACKAGE_VENDOR "bytewrist")
set(CPACK_PACKAGE_CONTACT "bytewrist maintainers <bytewrist@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "real-time controller daemon for the ByteWrist 3-DoF parallel robotic wrist")
set(CPACK_PACKAGE_DESCRIPTION
    "bytewristd drives the three RobStride motors of a ByteWrist over SocketCAN at a fixed rate, \
serves setpoints and status on a Unix socket, and runs as the systemd service bytewrist@WRIST. \
Includes bytewristctl (setpoints, kinematics, commissioning), bytewrist-emu (emulated motors on vcan) \
and a Python client module.")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# A cross build's package is for its target, not for the machine that made it (dpkg calls arm64
# what CMake calls aarch64); dpkg-shlibdeps finds the target's libraries through multiarch.
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL aarch64)
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
endif()
# systemd for the unit, sysusers and tmpfiles; python3 only for the client module; can-utils and
# iproute2 for bringing up and inspecting the bus.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, can-utils, iproute2")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)

# conffiles: dpkg keeps an operator's edits of the shipped example config across upgrades.
set(_debian_dir ${PROJECT_BINARY_DIR}/debian)
file(WRITE ${_debian_dir}/conffiles "${BYTEWRIST_CONFIG_DIR}/example.yaml\n")
foreach(script postinst prerm postrm)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/debian/${script} ${_debian_dir}/${script} @ONLY)
endforeach()
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${_debian_dir}/conffiles;${_debian_dir}/postinst;${_debian_dir}/prerm;${_debian_dir}/postrm")

include(CPack)
