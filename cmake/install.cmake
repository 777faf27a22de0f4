# Installation layout (GNUInstallDirs, relative to CMAKE_INSTALL_PREFIX unless noted): the programs
# in bin/ (their install() rules live next to their targets), and here the service files, the example
# configuration, the Python client and the documentation. The .deb (cmake/packaging.cmake) installs
# exactly this with the prefix /usr.

# systemd looks for units, sysusers.d and tmpfiles.d entries under lib/ of both /usr and /usr/local;
# these are not multiarch library directories, so they are spelled out rather than LIBDIR.
set(BYTEWRIST_UNIT_DIR lib/systemd/system)
set(BYTEWRIST_SYSUSERS_DIR lib/sysusers.d)
set(BYTEWRIST_TMPFILES_DIR lib/tmpfiles.d)
# The configuration of each wrist is machine state, read by the unit from /etc/bytewrist/%i.yaml
# whatever the prefix: an absolute destination (under DESTDIR when one is given).
set(BYTEWRIST_CONFIG_DIR /etc/bytewrist)
# The Python client goes where the system's python3 looks below the prefix, decided when the
# install runs (its prefix is known only then): lib/python3/dist-packages for /usr (Debian's
# directory for the system python3's pure modules, the .deb's), lib/python3.X/dist-packages for any
# other (Debian's python3 looks in /usr/local/lib/python3.X/dist-packages). A cross build's target
# runs the same Debian release, so the host's python3 names X.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # the system's, not a version manager's first on PATH
endif()
find_package(Python3 COMPONENTS Interpreter)
set(BYTEWRIST_PYTHON_DIR "" CACHE STRING
    "The Python client's directory below the prefix (empty: the system python3's, see above)")

# The unit names the installed bytewristd and README. Their directories below the prefix are known
# now, the prefix only when the install runs: `cmake --install --prefix P` and CPack (prefix /usr)
# install with a prefix of their own. So configure_file fills in the directories and leaves
# @CMAKE_INSTALL_PREFIX@ in the template, and the install step configures that with its own prefix.
set(BYTEWRIST_UNIT_BINDIR "@CMAKE_INSTALL_PREFIX@/${CMAKE_INSTALL_BINDIR}")
set(BYTEWRIST_UNIT_DOCDIR "@CMAKE_INSTALL_PREFIX@/${CMAKE_INSTALL_DOCDIR}")
# Staged under a name of its own per destination, so installs running side by side (the tests run
# cpack and cmake --install at the same time) never write each other's copy.
foreach(_unit bytewrist@.service bytewrist-restart@.service)
  set(_unit_template ${PROJECT_BINARY_DIR}/systemd/${_unit}.in)
  configure_file(systemd/${_unit} ${_unit_template} @ONLY)
  install(CODE "
    string(MD5 staging \"\$ENV{DESTDIR}|\${CMAKE_INSTALL_PREFIX}\")
    set(staged \"${PROJECT_BINARY_DIR}/systemd/\${staging}/${_unit}\")
    configure_file(\"${_unit_template}\" \"\${staged}\" @ONLY)
    file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${BYTEWRIST_UNIT_DIR}\" TYPE FILE FILES \"\${staged}\")
  ")
endforeach()
install(FILES systemd/bytewrist.sysusers DESTINATION ${BYTEWRIST_SYSUSERS_DIR} RENAME bytewrist.conf)
install(FILES systemd/bytewrist.tmpfiles DESTINATION ${BYTEWRIST_TMPFILES_DIR} RENAME bytewrist.conf)

# Installing the package must not reconfigure the robot's network by itself: the .network file is
# an example to copy into /etc/systemd/network/ (README, commissioning).
install(FILES systemd/80-bytewrist-can.network DESTINATION ${CMAKE_INSTALL_DATADIR}/bytewrist)

# The installed example is the repository's config for a robot's bus: can0 with other programs'
# frames foreign, where the repository's own copy names vcan0, trusted, for the demo and the tests. Made at configure time; a config whose interface
# line changed shape stops the configure instead of shipping vcan0.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS config/bytewrist.yaml)  # kept current
file(READ config/bytewrist.yaml _example)
set(_vcan_line "  interface: vcan0      # SocketCAN interface (can0 on the robot)")
string(FIND "${_example}" "${_vcan_line}" _at)
if(_at LESS 0)
  message(FATAL_ERROR "config/bytewrist.yaml: no line '${_vcan_line}' to make the robot's example from")
endif()
string(REPLACE "${_vcan_line}"
               "  interface: can0       # SocketCAN interface of the robot's wrist bus (vcan0: emulated)"
               _example "${_example}")
# On the robot no other program's frame is a drive's word (docs/SAFETY.md, "Who can reach the bus").
set(_trusted_line "  local_frames: trusted # frames other programs on this computer send: trusted on vcan (the emulator's)")
string(FIND "${_example}" "${_trusted_line}" _at)
if(_at LESS 0)
  message(FATAL_ERROR "config/bytewrist.yaml: no line '${_trusted_line}' to make the robot's example from")
endif()
string(REPLACE "${_trusted_line}"
               "  local_frames: foreign # frames other programs on this computer send: never a drive's word"
               _example "${_example}")
file(WRITE ${PROJECT_BINARY_DIR}/example.yaml "${_example}")
install(FILES ${PROJECT_BINARY_DIR}/example.yaml DESTINATION ${BYTEWRIST_CONFIG_DIR})
# bytewristctl's and bytewrist-view's default --config (and the socket from it) is this example
# where the package put it, never the source tree; a program in this build tree falls back to the
# build's own copy (tools/bytewristctl/default_paths.hpp).
foreach(_program bytewristctl bytewrist-view)
  if(TARGET ${_program})
    target_compile_definitions(${_program} PRIVATE
      BYTEWRIST_EXAMPLE_CONFIG="${BYTEWRIST_CONFIG_DIR}/example.yaml"
      BYTEWRIST_BUILD_PROGRAM_DIR="$<TARGET_FILE_DIR:${_program}>"
      BYTEWRIST_BUILD_EXAMPLE_CONFIG="${PROJECT_BINARY_DIR}/example.yaml")
  endif()
endforeach()

set(_python_minor "${Python3_VERSION_MINOR}")
install(CODE "
  set(dir \"${BYTEWRIST_PYTHON_DIR}\")
  if(NOT dir AND (CMAKE_INSTALL_PREFIX STREQUAL /usr OR \"${_python_minor}\" STREQUAL \"\"))
    set(dir lib/python3/dist-packages)
  elseif(NOT dir)
    set(dir lib/python3.${_python_minor}/dist-packages)
  endif()
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/\${dir}\" TYPE FILE
       FILES \"${PROJECT_SOURCE_DIR}/python/bytewrist_client.py\")
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/\${dir}\" TYPE DIRECTORY
       FILES \"${PROJECT_SOURCE_DIR}/python/bytewrist\" FILES_MATCHING PATTERN *.py PATTERN py.typed)
")

# bytewrist-post-install: after `cmake --install` (as root), what the .deb's postinst does (the
# postinst runs it): the service user, /run/bytewrist, and systemd told of the new units.
set(BYTEWRIST_INSTALLED_PREFIX "@CMAKE_INSTALL_PREFIX@")  # filled in by the install step
configure_file(cmake/bytewrist-post-install.in ${PROJECT_BINARY_DIR}/bytewrist-post-install.in @ONLY)
install(CODE "
  string(MD5 staging \"\$ENV{DESTDIR}|\${CMAKE_INSTALL_PREFIX}\")
  set(staged \"${PROJECT_BINARY_DIR}/post-install/\${staging}/bytewrist-post-install\")
  configure_file(\"${PROJECT_BINARY_DIR}/bytewrist-post-install.in\" \"\${staged}\" @ONLY)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SBINDIR}\" TYPE PROGRAM
       FILES \"\${staged}\")
")

install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
file(GLOB _docs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
if(_docs)
  install(FILES ${_docs} DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()
