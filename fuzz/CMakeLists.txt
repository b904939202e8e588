# libFuzzer targets, one per dialect, over an ASan+UBSan-instrumented copy of the compiler.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(STATUS "fuzz targets need clang; skipped")
  return()
endif()
set(sanitize -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
get_target_property(compiler_sources shiftlaw_compiler SOURCES)
get_target_property(runtime_sources shiftlaw_runtime SOURCES)
get_target_property(diagnostics_sources shiftlaw_support SOURCES)
get_target_property(targets_sources shiftlaw_targets SOURCES)
list(APPEND runtime_sources ${diagnostics_sources} ${targets_sources})
set(all_sources)
foreach(src ${compiler_sources})
  list(APPEND all_sources ${CMAKE_SOURCE_DIR}/${src})
endforeach()
foreach(src ${runtime_sources})
  list(APPEND all_sources ${CMAKE_SOURCE_DIR}/${src})
endforeach()
add_library(shiftlaw_compiler_fuzz STATIC ${all_sources})
target_include_directories(shiftlaw_compiler_fuzz PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(shiftlaw_compiler_fuzz PRIVATE ${sanitize})
target_link_libraries(shiftlaw_compiler_fuzz PUBLIC PkgConfig::GMPXX PkgConfig::MPFR fmt::fmt nlohmann_json::nlohmann_json)

foreach(dialect Native PySindy Seed)
  string(TOLOWER ${dialect} name)
  add_executable(fuzz_${name} fuzz_law.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE SHIFTLAW_FUZZ_DIALECT=${dialect})
  target_compile_options(fuzz_${name} PRIVATE ${sanitize})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE shiftlaw_compiler_fuzz)
  # A short run is part of the suite; the seed corpus is the examples directory.
  # New inputs go to the build tree's corpus, never into the source tree. That corpus starts
  # empty each time: libFuzzer first runs every input it holds, and a laws' corpus that reaches
  # the compiler (seconds an input under the sanitizers) would make the short run ever longer.
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz-corpus/${name})
  add_test(NAME fuzz_${name}_corpus
    COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/fuzz-corpus/${name}' && mkdir -p '${CMAKE_BINARY_DIR}/fuzz-corpus/${name}'")
  set_tests_properties(fuzz_${name}_corpus PROPERTIES FIXTURES_SETUP fuzz_${name}_corpus
    LABELS "fuzz;tools")
  add_test(NAME fuzz_${name}_short
    COMMAND fuzz_${name} -max_total_time=15 -timeout=60 -rss_limit_mb=4096 -max_len=2048
            -dict=${CMAKE_SOURCE_DIR}/fuzz/law.dict
            ${CMAKE_BINARY_DIR}/fuzz-corpus/${name} ${CMAKE_SOURCE_DIR}/fuzz/corpus/${name})
  set_tests_properties(fuzz_${name}_short PROPERTIES TIMEOUT 300 LABELS "fuzz;tools"
    FIXTURES_REQUIRED fuzz_${name}_corpus)
endforeach()

# The IR text parser and verifier (not a dialect, but user-reachable text all the same).
add_executable(fuzz_ir fuzz_ir.cpp)
target_compile_options(fuzz_ir PRIVATE ${sanitize})
target_link_options(fuzz_ir PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_ir PRIVATE shiftlaw_compiler_fuzz)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz-corpus/ir)
add_test(NAME fuzz_ir_short
  COMMAND fuzz_ir -max_total_time=10 -timeout=10 -rss_limit_mb=4096 -max_len=4096
          ${CMAKE_BINARY_DIR}/fuzz-corpus/ir ${CMAKE_SOURCE_DIR}/tests/ir)
set_tests_properties(fuzz_ir_short PROPERTIES TIMEOUT 120 LABELS "fuzz;tools")

# The command line's option parsing: the tools/ sources instrumented, the libraries below them
# as they are (the parser never reaches into them: nothing runs).
get_target_property(cli_sources shiftlaw_cli SOURCES)
set(cli_fuzz_sources)
foreach(src ${cli_sources})
  list(APPEND cli_fuzz_sources ${CMAKE_SOURCE_DIR}/${src})
endforeach()
add_executable(fuzz_cli fuzz_cli.cpp ${cli_fuzz_sources})
target_compile_options(fuzz_cli PRIVATE ${sanitize})
target_link_options(fuzz_cli PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_cli PRIVATE shiftlaw_compiler shiftlaw_sim shiftlaw_analysis shiftlaw_rtl shiftlaw_verify
  shiftlaw_synth shiftlaw_trainer shiftlaw_pipeline CLI11::CLI11)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz-corpus/cli)
add_test(NAME fuzz_cli_short
  COMMAND fuzz_cli -max_total_time=15 -timeout=10 -rss_limit_mb=4096 -max_len=1024
          ${CMAKE_BINARY_DIR}/fuzz-corpus/cli ${CMAKE_SOURCE_DIR}/fuzz/corpus/cli)
set_tests_properties(fuzz_cli_short PROPERTIES TIMEOUT 120 LABELS "fuzz;tools")

# The trainer's readers of user files (the distiller's CSV, policy.json) and just what they
# need, instrumented alike. No -march=native: every file here that sees Eigen types must agree.
set(reader_sources trainer/sindy/dataset.cpp trainer/sindy/columns.cpp trainer/rl/policy.cpp
  trainer/rl/policy_json.cpp trainer/rl/mlp.cpp trainer/rl/fork_join.cpp trainer/rl/normalizer.cpp trainer/rl/env.cpp
  trainer/rl/prior.cpp sim/controllers.cpp
  sim/summary.cpp sim/rng.cpp sim/plants/gym.cpp sim/plants/delfly.cpp sim/plants/registry.cpp)
list(TRANSFORM reader_sources PREPEND ${CMAKE_SOURCE_DIR}/)
add_library(shiftlaw_readers_fuzz STATIC ${reader_sources})
target_compile_options(shiftlaw_readers_fuzz PRIVATE ${sanitize})
target_link_libraries(shiftlaw_readers_fuzz PUBLIC shiftlaw_compiler_fuzz Eigen3::Eigen)

# name, seconds of the short run, longest input, extra libFuzzer flags.
function(shiftlaw_reader_fuzzer name seconds max_len)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE ${sanitize})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE shiftlaw_readers_fuzz)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz-corpus/${name})
  add_test(NAME fuzz_${name}_short
    COMMAND fuzz_${name} -max_total_time=${seconds} -timeout=10 -rss_limit_mb=4096
            -max_len=${max_len} ${ARGN}
            ${CMAKE_BINARY_DIR}/fuzz-corpus/${name} ${CMAKE_SOURCE_DIR}/fuzz/corpus/${name})
  set_tests_properties(fuzz_${name}_short PROPERTIES TIMEOUT 120 LABELS "fuzz;tools")
endfunction()
shiftlaw_reader_fuzzer(csv 10 4096)
shiftlaw_reader_fuzzer(policy 15 8192 -dict=${CMAKE_SOURCE_DIR}/fuzz/policy.dict)
