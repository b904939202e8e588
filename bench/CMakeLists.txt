# Benchmarks (not part of the tests): build/bench/bench_compile
add_executable(bench_compile bench_compile.cpp)
target_link_libraries(bench_compile PRIVATE shiftlaw_compiler benchmark::benchmark)
target_compile_definitions(bench_compile PRIVATE SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
