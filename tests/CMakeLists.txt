# GoogleTest suites; each executable is one ctest entry per test (gtest_discover_tests).
include(GoogleTest)

function(shiftlaw_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE shiftlaw_compiler shiftlaw_sim GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SHIFTLAW_BINARY="$<TARGET_FILE:shiftlaw>")
  add_dependencies(${name} shiftlaw)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

shiftlaw_test(test_law)
shiftlaw_test(test_diagnostics)
shiftlaw_test(test_passes)
shiftlaw_test(test_functions)
shiftlaw_test(test_factor_exact)
shiftlaw_test(test_ir)
shiftlaw_test(test_registry)
shiftlaw_test(test_layers)
shiftlaw_test(test_plants)
shiftlaw_test(test_delfly_scenarios)
shiftlaw_test(test_closed_loop)
shiftlaw_test(test_synth)
shiftlaw_test(test_compile)
shiftlaw_test(test_cli)
shiftlaw_test(test_hardware)
shiftlaw_test(test_rtl_templates)
shiftlaw_test(test_spi)
target_compile_definitions(test_rtl_templates PRIVATE SHIFTLAW_VERILATOR_ROOT="${VERILATOR_ROOT}")
shiftlaw_test(test_rl)
target_link_libraries(test_rl PRIVATE shiftlaw_trainer)
shiftlaw_test(test_rl_delfly)
target_link_libraries(test_rl_delfly PRIVATE shiftlaw_pipeline)
shiftlaw_test(test_rl_parallel)
target_link_libraries(test_rl_parallel PRIVATE shiftlaw_trainer)
shiftlaw_test(test_train)
shiftlaw_test(test_sindy)
target_link_libraries(test_sindy PRIVATE shiftlaw_trainer)
shiftlaw_test(test_plots)
shiftlaw_test(test_document)
target_link_libraries(test_document PRIVATE shiftlaw_pipeline)
shiftlaw_test(test_pipeline)
target_link_libraries(test_pipeline PRIVATE shiftlaw_pipeline)

# `shiftlaw run` end to end, the README's main job. run.fresh runs the pendulum defaults into a
# fresh directory (minutes) and checks the acceptance; the tests that need a finished run
# (cache, damage, a target change) require it as a fixture and work on copies of it.
# run.interrupted kills a run in every stage and checks it resumes to the same summary.
add_executable(test_run test_run.cpp)
target_link_libraries(test_run PRIVATE shiftlaw_pipeline GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_run PRIVATE
  SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SHIFTLAW_BINARY="$<TARGET_FILE:shiftlaw>"
  SHIFTLAW_RUN_DIR="${CMAKE_BINARY_DIR}/test-run")
add_dependencies(test_run shiftlaw)
add_test(NAME run.fresh COMMAND test_run --gtest_filter=RunFresh.*)
add_test(NAME run.cached COMMAND test_run --gtest_filter=RunCached.*)
add_test(NAME run.interrupted COMMAND test_run --gtest_filter=RunInterrupted.*)
add_test(NAME run.bad_input COMMAND test_run --gtest_filter=RunBadInput.*)
# COST: the longest entries start first, so with -j2 they do not end the suite alone.
set_tests_properties(run.fresh PROPERTIES FIXTURES_SETUP pendulum_run TIMEOUT 900 COST 1000)
set_tests_properties(run.cached run.interrupted PROPERTIES FIXTURES_REQUIRED pendulum_run TIMEOUT 900)
set_tests_properties(run.interrupted PROPERTIES COST 900)

# The thesis stage on run.fresh's finished run, with small grids.
add_executable(test_thesis test_thesis.cpp)
target_link_libraries(test_thesis PRIVATE shiftlaw_pipeline GTest::gtest_main)
target_compile_definitions(test_thesis PRIVATE
  SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SHIFTLAW_BINARY="$<TARGET_FILE:shiftlaw>"
  SHIFTLAW_RUN_DIR="${CMAKE_BINARY_DIR}/test-run")
add_dependencies(test_thesis shiftlaw)
add_test(NAME run.thesis COMMAND test_thesis)
set_tests_properties(run.thesis PROPERTIES FIXTURES_REQUIRED pendulum_run TIMEOUT 900)

# Every documented command, run (tests/test_docs.cpp says how they are shortened); the
# pendulum runs start from run.fresh's.
add_executable(test_docs test_docs.cpp)
target_link_libraries(test_docs PRIVATE fmt::fmt GTest::gtest_main)
target_include_directories(test_docs PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(test_docs PRIVATE
  SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SHIFTLAW_BINARY="$<TARGET_FILE:shiftlaw>"
  SHIFTLAW_RUN_DIR="${CMAKE_BINARY_DIR}/test-run")
add_dependencies(test_docs shiftlaw)
gtest_discover_tests(test_docs TEST_PREFIX docs. DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED pendulum_run COST 800)

shiftlaw_test(test_distill_checks)
target_link_libraries(test_distill_checks PRIVATE shiftlaw_trainer)
shiftlaw_test(test_readers)
target_link_libraries(test_readers PRIVATE shiftlaw_trainer)

# The generator behind scripts/random-laws-check.sh (not a test itself).
add_executable(random_law_tool random_law_tool.cpp)
target_link_libraries(random_law_tool PRIVATE fmt::fmt)
shiftlaw_test(test_options)
target_link_libraries(test_options PRIVATE shiftlaw_cli)
shiftlaw_test(test_cancellation)
shiftlaw_test(test_limits)
shiftlaw_test(test_progress)
target_link_libraries(test_progress PRIVATE shiftlaw_trainer)
shiftlaw_test(test_names)
