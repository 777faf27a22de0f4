# A program of its own that commands a wrist through the installed C++ client:
#   cmake -S examples/cpp-client -B build-example -DCMAKE_PREFIX_PATH=<bytewrist's install prefix>
#   cmake --build build-example && build-example/move-wrist /run/bytewrist/left.sock 0.1 0.05 0
cmake_minimum_required(VERSION 3.22)
project(move_wrist LANGUAGES CXX)

find_package(bytewrist 0.1 CONFIG REQUIRED)

add_executable(move-wrist move_wrist.cpp)
target_link_libraries(move-wrist PRIVATE bytewrist::client)
