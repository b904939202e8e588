# Benchmarks (not part of the tests): build/bench/bench_compile
add_executable(bench_compile bench_compile.cpp)
target_link_libraries(bench_compile PRIVATE shiftlaw_compiler benchmark::benchmark)
target_compile_definitions(bench_compile PRIVATE SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(bench_closed_loop bench_closed_loop.cpp)
target_link_libraries(bench_closed_loop PRIVATE shiftlaw_compiler shiftlaw_sim benchmark::benchmark)
target_compile_definitions(bench_closed_loop PRIVATE SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Not a timing benchmark: the greedy tiling's distance from the exhaustive optimum, by law size.
add_executable(factor_gap factor_gap.cpp)
target_link_libraries(factor_gap PRIVATE shiftlaw_compiler fmt::fmt)

add_executable(bench_sindy bench_sindy.cpp)
target_link_libraries(bench_sindy PRIVATE shiftlaw_trainer benchmark::benchmark)

# Teacher training throughput (issue 13): steps/s, GFLOP/s and the fraction of peak.
add_executable(bench_train bench_train.cpp)
target_link_libraries(bench_train PRIVATE shiftlaw_trainer benchmark::benchmark fmt::fmt)
