# Benchmarks (not part of the tests): build/bench/bench_compile
add_executable(bench_compile bench_compile.cpp)
target_link_libraries(bench_compile PRIVATE shiftlaw_compiler benchmark::benchmark)
target_compile_definitions(bench_compile PRIVATE SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(bench_closed_loop bench_closed_loop.cpp)
target_link_libraries(bench_closed_loop PRIVATE shiftlaw_compiler shiftlaw_rtl benchmark::benchmark)
target_compile_definitions(bench_closed_loop PRIVATE SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Not a timing benchmark: the greedy tiling's distance from the exhaustive optimum, by law size.
add_executable(factor_gap factor_gap.cpp)
target_link_libraries(factor_gap PRIVATE shiftlaw_compiler fmt::fmt)

add_executable(bench_sindy bench_sindy.cpp)
target_link_libraries(bench_sindy PRIVATE shiftlaw_trainer benchmark::benchmark)

# Teacher training throughput (issue 13): steps/s, GFLOP/s and the fraction of peak.
add_executable(bench_train bench_train.cpp)
target_link_libraries(bench_train PRIVATE shiftlaw_trainer benchmark::benchmark fmt::fmt)

# The products alone: Eigen against OpenBLAS's sgemm when Debian's libopenblas-dev is there.
add_executable(bench_gemm bench_gemm.cpp)
target_link_libraries(bench_gemm PRIVATE shiftlaw_trainer benchmark::benchmark)
find_library(OPENBLAS_LIBRARY openblas)
find_path(OPENBLAS_INCLUDE_DIR openblas_config.h PATH_SUFFIXES openblas-pthread openblas)
if(OPENBLAS_LIBRARY AND OPENBLAS_INCLUDE_DIR)
  target_compile_definitions(bench_gemm PRIVATE SHIFTLAW_HAVE_OPENBLAS)
  target_include_directories(bench_gemm PRIVATE ${OPENBLAS_INCLUDE_DIR})
  target_link_libraries(bench_gemm PRIVATE ${OPENBLAS_LIBRARY})
endif()
