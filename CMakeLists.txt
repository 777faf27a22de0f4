cmake_minimum_required(VERSION 3.25)
project(bytewrist VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BYTEWRIST_WERROR "Treat warnings as errors" ON)
option(BYTEWRIST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BYTEWRIST_TSAN "Build with ThreadSanitizer" OFF)
option(BYTEWRIST_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(BYTEWRIST_WERROR)
  add_compile_options(-Werror)
endif()
if(BYTEWRIST_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(BYTEWRIST_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

include(cmake/modules.cmake)

# The library, one static module per folder of src/. Pure cores first, thin edges after; each module
# names only what it needs, so the cores stay free of I/O dependencies.
bytewrist_module(kinematics DEPS Eigen3::Eigen)
bytewrist_module(robstride)
bytewrist_module(can DEPS bytewrist_robstride)
bytewrist_module(config DEPS bytewrist_kinematics bytewrist_robstride yaml-cpp)
bytewrist_module(control DEPS bytewrist_kinematics bytewrist_robstride)
bytewrist_module(ipc DEPS nlohmann_json::nlohmann_json Threads::Threads)
bytewrist_module(daemon DEPS bytewrist_config bytewrist_control bytewrist_can bytewrist_ipc
                 spdlog::spdlog PkgConfig::SYSTEMD Threads::Threads)
add_library(bytewrist INTERFACE)
target_link_libraries(bytewrist INTERFACE ${BYTEWRIST_MODULES})

add_subdirectory(src)
add_subdirectory(tools)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(BYTEWRIST_BENCH)
  add_subdirectory(bench)
endif()

install(FILES config/bytewrist.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/bytewrist
        RENAME example.yaml)
