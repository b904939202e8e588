# GoogleTest suites; each executable is one ctest entry per test (gtest_discover_tests).
#
# Every test carries one tier label (docs/architecture.md, "Tests"):
#   unit   in process, on the libraries alone: no external program runs (ctest -L unit)
#   tools  runs an external program: shiftlaw itself, verilator, yosys, nextpnr, a C compiler,
#          gnuplot, chromium, or a fuzzer
#   e2e    `shiftlaw run` end to end, and every command the docs show
# shiftlaw_test(name TIER [TOOLS filter]): the executable's tests get TIER, except those that
# match the gtest filter (Suite.Test patterns separated by ':'), which get tools.
include(GoogleTest)
add_custom_target(unit_tests COMMENT "The test executables of the unit tier")

function(shiftlaw_test name tier)
  cmake_parse_arguments(PARSE_ARGV 2 T "" "TOOLS" "")
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE shiftlaw_compiler shiftlaw_verify shiftlaw_synth
    GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SHIFTLAW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SHIFTLAW_BINARY="$<TARGET_FILE:shiftlaw>")
  set(discover DISCOVERY_TIMEOUT 60)
  if(T_TOOLS)
    add_dependencies(${name} shiftlaw)
    gtest_discover_tests(${name} ${discover} TEST_FILTER "${T_TOOLS}" TEST_LIST ${name}_tools
      PROPERTIES TIMEOUT 600 LABELS tools)
    gtest_discover_tests(${name} ${discover} TEST_FILTER "-${T_TOOLS}" TEST_LIST ${name}_${tier}
      PROPERTIES TIMEOUT 600 LABELS ${tier})
  else()
    if(NOT tier STREQUAL "unit")
      add_dependencies(${name} shiftlaw) # the tests run it
    endif()
    gtest_discover_tests(${name} ${discover} PROPERTIES TIMEOUT 600 LABELS ${tier})
  endif()
  if(tier STREQUAL "unit")
    add_dependencies(unit_tests ${name})
  endif()
endfunction()

shiftlaw_test(test_law unit)
shiftlaw_test(test_diagnostics unit)
shiftlaw_test(test_passes unit)
shiftlaw_test(test_functions unit)
shiftlaw_test(test_function_bounds unit)
shiftlaw_test(test_factor_exact unit)
shiftlaw_test(test_ir unit)
shiftlaw_test(test_registry unit)
shiftlaw_test(test_layers unit)
shiftlaw_test(test_plants unit)
shiftlaw_test(test_delfly_scenarios unit)
shiftlaw_test(test_closed_loop tools)
shiftlaw_test(test_synth tools)
shiftlaw_test(test_netlist tools)
shiftlaw_test(test_certificate tools)
shiftlaw_test(test_compile unit)
shiftlaw_test(test_cli tools)
shiftlaw_test(test_hardware tools)
shiftlaw_test(test_rtl_templates tools)
shiftlaw_test(test_spi tools)
target_compile_definitions(test_rtl_templates PRIVATE SHIFTLAW_VERILATOR_ROOT="${VERILATOR_ROOT}")
shiftlaw_test(test_rl unit)
target_link_libraries(test_rl PRIVATE shiftlaw_trainer)
shiftlaw_test(test_rl_delfly unit)
target_link_libraries(test_rl_delfly PRIVATE shiftlaw_pipeline)
shiftlaw_test(test_rl_parallel unit)
target_link_libraries(test_rl_parallel PRIVATE shiftlaw_trainer)
shiftlaw_test(test_train tools)
shiftlaw_test(test_sindy unit TOOLS "SindyDistill.*:SindySearch.*:SindyCost.*:SindySaturation.*:SindyConstrained.BoundFlagKeepsCoefficientsInRange:SindyDagger.*")
target_link_libraries(test_sindy PRIVATE shiftlaw_trainer)
shiftlaw_test(test_plots tools)
shiftlaw_test(test_document unit TOOLS "HtmlInBrowser.*")
target_link_libraries(test_document PRIVATE shiftlaw_pipeline)
shiftlaw_test(test_pipeline unit)
target_link_libraries(test_pipeline PRIVATE shiftlaw_pipeline)
shiftlaw_test(test_stage_results unit)
target_link_libraries(test_stage_results PRIVATE shiftlaw_pipeline)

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
set_tests_properties(run.fresh run.cached run.interrupted run.bad_input PROPERTIES LABELS e2e)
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
set_tests_properties(run.thesis PROPERTIES FIXTURES_REQUIRED pendulum_run TIMEOUT 900 LABELS e2e)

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
  PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED pendulum_run COST 800 LABELS e2e)

shiftlaw_test(test_distill_checks unit TOOLS "DistillChecks.RepeatedColumnIsAnErrorAtItsSecondOccurrence:DistillChecks.TargetThatIsAlsoAnInputIsAnError:DistillChecks.EnvMustOwnTheInputsAndTargets:DistillChecks.OneEpisodeReportsNoHeldOutMse")
target_link_libraries(test_distill_checks PRIVATE shiftlaw_trainer)
shiftlaw_test(test_readers unit)
target_link_libraries(test_readers PRIVATE shiftlaw_trainer)

# The generator behind scripts/random-laws-check.sh (not a test itself).
add_executable(random_law_tool random_law_tool.cpp)
target_link_libraries(random_law_tool PRIVATE fmt::fmt)
shiftlaw_test(test_options unit)
shiftlaw_test(test_flag_contexts unit)
target_link_libraries(test_flag_contexts PRIVATE shiftlaw_cli)
target_link_libraries(test_options PRIVATE shiftlaw_cli)
shiftlaw_test(test_cancellation tools)
shiftlaw_test(test_limits unit)
shiftlaw_test(test_progress unit)
target_link_libraries(test_progress PRIVATE shiftlaw_trainer)
shiftlaw_test(test_names unit)
shiftlaw_test(test_build_cache unit)
shiftlaw_test(test_hold unit)
shiftlaw_test(test_local_gains unit)
target_link_libraries(test_local_gains PRIVATE shiftlaw_trainer)
shiftlaw_test(test_loop_analysis unit)
target_link_libraries(test_loop_analysis PRIVATE shiftlaw_analysis)
shiftlaw_test(test_population_stability unit)
target_link_libraries(test_population_stability PRIVATE shiftlaw_analysis)
# A plant of the test's own through train, eval, distill and cosim (verilator: tools).
shiftlaw_test(test_toy_plant tools)
target_link_libraries(test_toy_plant PRIVATE shiftlaw_trainer)

# Every test is in exactly one tier.
add_test(NAME tiers.every_test_has_one
  COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tiers.cmake)
set_tests_properties(tiers.every_test_has_one PROPERTIES LABELS tools) # it runs ctest
