# Benchmarks and measuring tools (they report; they never fail the build).
find_package(benchmark REQUIRED)

# Google Benchmark: the kinematics against the paper's method.
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE bytewrist_kinematics benchmark::benchmark)

# bytewrist-bench-loop: the daemon's loop timed on the socketpair double or a CAN interface
# (bench/perf).
add_executable(bytewrist-bench-loop loop/main.cpp)
target_link_libraries(bytewrist-bench-loop PRIVATE bytewrist_loop bytewrist_daemon bytewrist_emu
  CLI11::CLI11)

# libbytewrist-malloc-count.so: heap allocations per thread of a running program (LD_PRELOAD;
# bench/perf).
add_library(bytewrist-malloc-count SHARED malloc_count/malloc_count.cpp)
target_compile_options(bytewrist-malloc-count PRIVATE -fno-builtin)
