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

# bytewrist-view: the live view in the browser, an HTTP server (Debian's cpp-httplib) over the
# daemon's client, with its page and the page's JavaScript libraries (uPlot, three.js: npm ci by
# tools/setup into the build, tools/bytewrist-view/web/package-lock.json) embedded in the program.
# A cross build leaves it out: the cross kit has no cpp-httplib for the target.
if(CMAKE_CROSSCOMPILING)
  set(_view_default OFF)
else()
  set(_view_default ON)
endif()
option(BYTEWRIST_VIEW "Build bytewrist-view (needs cpp-httplib and the page's npm packages)"
       ${_view_default})
if(BYTEWRIST_VIEW)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  set(BYTEWRIST_VIEW_NODE_MODULES ${PROJECT_BINARY_DIR}/npm/node_modules CACHE PATH
      "Where npm ci put the page's libraries (tools/setup does)")
  set(_web ${CMAKE_CURRENT_SOURCE_DIR}/bytewrist-view/web)
  set(_npm ${BYTEWRIST_VIEW_NODE_MODULES})
  set(_view_assets
      /index.html=${_web}/index.html /view.js=${_web}/view.js /view.css=${_web}/view.css
      /wrist3d.js=${_web}/wrist3d.js
      /uPlot.iife.min.js=${_npm}/uplot/dist/uPlot.iife.min.js
      /uPlot.min.css=${_npm}/uplot/dist/uPlot.min.css
      /three.module.min.js=${_npm}/three/build/three.module.min.js
      /licenses/uPlot.txt=${_npm}/uplot/LICENSE /licenses/three.txt=${_npm}/three/LICENSE)
  set(_view_files "")
  foreach(_asset IN LISTS _view_assets)
    string(REGEX REPLACE "^[^=]*=" "" _file "${_asset}")
    if(NOT EXISTS ${_file})
      message(FATAL_ERROR "bytewrist-view: ${_file} is missing: tools/setup installs the page's "
                          "npm packages (or configure with -DBYTEWRIST_VIEW=OFF)")
    endif()
    list(APPEND _view_files ${_file})
  endforeach()
  set(_view_embedded ${CMAKE_CURRENT_BINARY_DIR}/view_page_assets.cpp)
  add_custom_command(OUTPUT ${_view_embedded}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_view_embedded} "-DASSETS=${_view_assets}"
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${_view_files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding the live view's page" VERBATIM)
  add_executable(bytewrist-view bytewrist-view/control_gate.cpp bytewrist-view/live_feed.cpp
    bytewrist-view/main.cpp bytewrist-view/replay.cpp bytewrist-view/view_server.cpp
    bytewrist-view/wrist_drawing.cpp bytewristctl/default_paths.cpp ${_view_embedded})
  target_include_directories(bytewrist-view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bytewrist-view
    ${CMAKE_CURRENT_SOURCE_DIR}/bytewristctl)
  target_link_libraries(bytewrist-view PRIVATE bytewrist_ipc bytewrist_config bytewrist_control
    bytewrist_kinematics bytewrist_loop bytewrist_robstride bytewrist_can bytewrist_rt
    bytewrist_version PkgConfig::HTTPLIB CLI11::CLI11 nlohmann_json::nlohmann_json
    Threads::Threads)
  install(TARGETS bytewrist-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
