# The oldest CMake supported is Ubuntu 22.04's (JetPack 6); newer ones build with their own policies.
cmake_minimum_required(VERSION 3.22...3.31)
project(bytewrist VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings are errors where the project's own checks build (tools/test, tools/sanitize, CI); a
# robot's build with another compiler's new warnings still succeeds.
option(BYTEWRIST_WERROR "Treat warnings as errors" OFF)
option(BYTEWRIST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BYTEWRIST_TSAN "Build with ThreadSanitizer" OFF)
option(BYTEWRIST_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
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
option(BYTEWRIST_FUZZ "Build the libFuzzer targets of fuzz/ (clang; run them with tools/fuzz)" OFF)
if(BYTEWRIST_FUZZ)
  include(cmake/fuzz.cmake)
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
include(cmake/version.cmake)
# The library's modules (src/CMakeLists.txt), then the programs over them.
add_subdirectory(src)
# GCC fuses a*b+c into one multiply-add on arm64 by default, which rounds differently from amd64:
# the kinematics, held to exact values by its tests, computes the same on both.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  target_compile_options(bytewrist_kinematics PRIVATE -ffp-contract=off)
endif()
add_subdirectory(tools)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(BYTEWRIST_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/install.cmake)
include(cmake/client_package.cmake)
include(cmake/packaging.cmake)
