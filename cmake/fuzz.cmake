# libFuzzer targets (fuzz/*.cpp -> fuzz_NAME), built with clang in a separate build (tools/fuzz).
# Every object of the build is compiled with coverage instrumentation and ASan+UBSan, so the library
# code the harnesses reach is both explored and checked; UB aborts instead of being reported and
# skipped, so libFuzzer sees it as a crash.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BYTEWRIST_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(BYTEWRIST_FUZZ_SANITIZERS address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${BYTEWRIST_FUZZ_SANITIZERS} -fno-omit-frame-pointer
                    -fno-sanitize-recover=all -g)
add_link_options(-fsanitize=${BYTEWRIST_FUZZ_SANITIZERS})

# Each harness names the module it exercises.
set(BYTEWRIST_FUZZ_TARGETS
    "at_packet_parser:robstride"
    "frame_decoder:robstride"
    "frame_text:robstride"
    "ipc_request:ipc"
    "config_loader:config")

# Called at the end of the top-level CMakeLists.txt, when every module target exists.
function(bytewrist_add_fuzz_targets)
  foreach(entry IN LISTS BYTEWRIST_FUZZ_TARGETS)
    string(REPLACE ":" ";" parts ${entry})
    list(GET parts 0 name)
    list(GET parts 1 module)
    if(NOT TARGET bytewrist_${module})
      message(FATAL_ERROR "fuzz_${name}: no module ${module}")
    endif()
    add_executable(fuzz_${name} ${PROJECT_SOURCE_DIR}/fuzz/${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE bytewrist_${module})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL bytewrist_add_fuzz_targets)
