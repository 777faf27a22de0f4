# Cross build for 64-bit Arm Linux (a Jetson, a Raspberry Pi 4/5) with Debian's cross toolchain
# (g++-aarch64-linux-gnu) and the arm64 libraries installed beside the host's (dpkg multiarch:
# /usr/lib/aarch64-linux-gnu). `tools/setup --arm64` installs both and builds into build-arm64/.
#
# BYTEWRIST_ARM64_SYSROOT (optional, environment or -D): a folder holding the arm64 packages that
# cannot be installed beside their amd64 twins (libyaml-cpp-dev), unpacked by tools/setup; it is
# searched before the system. The tests' binaries run through qemu-aarch64-static (ctest and
# gtest_discover_tests use CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# GCC notes that std::pair passing changed in GCC 10.1 (an ABI note, not a warning): the whole
# build uses one compiler.
set(CMAKE_CXX_FLAGS_INIT -Wno-psabi)

if(NOT BYTEWRIST_ARM64_SYSROOT AND DEFINED ENV{BYTEWRIST_ARM64_SYSROOT})
  set(BYTEWRIST_ARM64_SYSROOT "$ENV{BYTEWRIST_ARM64_SYSROOT}")
endif()
# Passed on to the try_compile projects CMake configures with this file.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES BYTEWRIST_ARM64_SYSROOT)
if(BYTEWRIST_ARM64_SYSROOT)
  list(PREPEND CMAKE_PREFIX_PATH ${BYTEWRIST_ARM64_SYSROOT}/usr)
  include_directories(SYSTEM ${BYTEWRIST_ARM64_SYSROOT}/usr/include)
endif()

# Programs (ninja, pkg-config, python3) come from the host; libraries, headers and packages only
# from the arm64 directories: the host's /usr/lib/x86_64-linux-gnu is never searched because
# CMAKE_LIBRARY_ARCHITECTURE names aarch64-linux-gnu.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")

find_program(BYTEWRIST_QEMU_AARCH64 qemu-aarch64-static)
if(BYTEWRIST_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${BYTEWRIST_QEMU_AARCH64})
endif()
