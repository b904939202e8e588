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
shiftlaw_test(test_factor_exact)
shiftlaw_test(test_ir)
shiftlaw_test(test_plants)
shiftlaw_test(test_closed_loop)
shiftlaw_test(test_synth)
shiftlaw_test(test_compile)
shiftlaw_test(test_cli)
shiftlaw_test(test_hardware)
shiftlaw_test(test_rl)
target_link_libraries(test_rl PRIVATE shiftlaw_trainer)
shiftlaw_test(test_train)
shiftlaw_test(test_sindy)
target_link_libraries(test_sindy PRIVATE shiftlaw_trainer)
shiftlaw_test(test_distill_checks)
target_link_libraries(test_distill_checks PRIVATE shiftlaw_trainer)
shiftlaw_test(test_readers)
target_link_libraries(test_readers PRIVATE shiftlaw_trainer)

# The generator behind scripts/random-laws-check.sh (not a test itself).
add_executable(random_law_tool random_law_tool.cpp)
target_link_libraries(random_law_tool PRIVATE fmt::fmt)
