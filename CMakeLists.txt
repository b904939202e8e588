cmake_minimum_required(VERSION 3.22)
project(shiftlaw VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SHIFTLAW_FUZZ "Build the libFuzzer targets (needs clang)" ON)
option(SHIFTLAW_WERROR "Treat warnings as errors" OFF)

find_package(PkgConfig REQUIRED)
pkg_check_modules(GMPXX REQUIRED IMPORTED_TARGET gmpxx gmp)
# MPFR: correctly rounded sin, cos and tanh for the function tables and verify's reference.
pkg_check_modules(MPFR REQUIRED IMPORTED_TARGET mpfr)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(benchmark REQUIRED)
find_package(verilator REQUIRED HINTS /usr/share/verilator $ENV{VERILATOR_ROOT})
find_program(VERILATOR_EXECUTABLE verilator REQUIRED)
find_program(YOSYS_EXECUTABLE yosys REQUIRED)

add_compile_options(-Wall -Wextra)
# Eigen's GEMM packs its operands into buffers it allocates per product, on the heap above this
# many bytes (128 KiB by default). A [256, 256] layer's buffers are just above it, and glibc
# hands such blocks back to the kernel when freed, so every product paid page faults and
# zeroing: SAC at [256, 256] ran at 33 steps/s instead of 240. 1 MiB keeps every buffer of a
# [400, 300] network at batch 256 on the stack. Defined for every target, so that all
# translation units see one definition of Eigen's templates.
add_compile_definitions(EIGEN_STACK_ALLOCATION_LIMIT=1048576)
if(SHIFTLAW_WERROR)
  add_compile_options(-Werror)
endif()
add_compile_definitions(SHIFTLAW_VERSION="${PROJECT_VERSION}")

# support: source locations and user errors, file reading, atomic writes, cancellation,
# progress and subprocesses, shared by every layer and depending on none.
add_library(shiftlaw_support support/diagnostics.cpp support/atomic_file.cpp support/hash.cpp support/shared_object.cpp
  support/cancellation.cpp support/progress.cpp support/subprocess.cpp support/json_file.cpp)
target_include_directories(shiftlaw_support PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_support PUBLIC fmt::fmt nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# runtime: the bit-exact fixed-point tape and its interpreter; depends on nothing in compiler/.
add_library(shiftlaw_runtime runtime/tape.cpp runtime/law_impl.cpp runtime/math_function.cpp)
target_include_directories(shiftlaw_runtime PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_runtime PUBLIC nlohmann_json::nlohmann_json)

# targets: the one table of FPGA targets, read by compile, synth and the CLI.
add_library(shiftlaw_targets compiler/targets/targets.cpp compiler/targets/fit.cpp)
target_include_directories(shiftlaw_targets PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_targets PUBLIC shiftlaw_support fmt::fmt)

# compiler: frontend, law model, IR, passes, backend, driver. Every file in compiler/passes is a
# pass or a helper of one: a new pass is its file plus its row in registry.cpp, nothing here.
file(GLOB pass_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR} compiler/passes/*.cpp)
add_library(shiftlaw_compiler
  ${pass_sources}
  compiler/frontend/lexer.cpp
  compiler/frontend/parser.cpp
  compiler/frontend/dialects.cpp
  compiler/frontend/sema.cpp
  compiler/law/polynomial.cpp
  compiler/law/coefficients.cpp
  compiler/law/quantizer.cpp
  compiler/law/implement.cpp
  compiler/law/identifiers.cpp
  compiler/law/functions.cpp
  compiler/ir/ir.cpp
  compiler/ir/verifier.cpp
  compiler/ir/parser.cpp
  compiler/targets/mul_split.cpp
  compiler/backend/names.cpp
  compiler/backend/verilog.cpp
  compiler/backend/c_model.cpp compiler/backend/gappa.cpp
  compiler/driver/formats.cpp
  compiler/driver/report.cpp
  compiler/driver/ports.cpp
  compiler/driver/precision.cpp
  compiler/driver/compile.cpp)
target_include_directories(shiftlaw_compiler PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_compiler PUBLIC shiftlaw_support shiftlaw_targets shiftlaw_runtime PkgConfig::GMPXX PkgConfig::MPFR fmt::fmt
  nlohmann_json::nlohmann_json)

# rtl_templates: the hand-written Verilog and Verilator C++ (the harness shared by verify and
# cosim, the serial wrapper, pin constraints), embedded into shiftlaw_rtl at build time so an
# installed binary needs no source tree (sim/rtl/rtl_template.h). A new template is a row here.
set(RTL_TEMPLATES
  harness/harness.h
  harness/ports.h.in
  harness/verify_main.cpp
  harness/cosim_abi.h
  harness/cosim_lib.cpp
  harness/spi_master.h
  harness/cosim_spi_lib.cpp
  serial_wrapper.v.in
  up5k_sg48.pcf
  shiftlaw_spi.v
  spi_wrapper.v.in
  board_top.v.in
  boards/upduino3.pcf
  boards/icebreaker.pcf)
set(RTL_TEMPLATES_CPP ${CMAKE_BINARY_DIR}/rtl_templates_embedded.cpp)
list(TRANSFORM RTL_TEMPLATES PREPEND ${CMAKE_SOURCE_DIR}/rtl_templates/ OUTPUT_VARIABLE RTL_TEMPLATE_FILES)
string(JOIN "," RTL_TEMPLATE_LIST ${RTL_TEMPLATES})
add_custom_command(OUTPUT ${RTL_TEMPLATES_CPP}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}/rtl_templates
    -DFILES=${RTL_TEMPLATE_LIST} -DOUTPUT=${RTL_TEMPLATES_CPP}
    -P ${CMAKE_SOURCE_DIR}/rtl_templates/embed.cmake
  DEPENDS ${RTL_TEMPLATE_FILES} ${CMAKE_SOURCE_DIR}/rtl_templates/embed.cmake
  COMMENT "Embedding rtl_templates/" VERBATIM)

# sim: plants and episodes, the controllers that run in them (float law, tape, native C model).
add_library(shiftlaw_sim sim/rng.cpp sim/plant_setup.cpp sim/rollout_csv.cpp sim/plants/gym.cpp
  sim/plants/delfly.cpp sim/plants/registry.cpp sim/controllers.cpp sim/summary.cpp sim/plot.cpp
  sim/plot_figures.cpp sim/native_model.cpp sim/hold.cpp)
target_include_directories(shiftlaw_sim PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_sim PUBLIC shiftlaw_support shiftlaw_runtime PkgConfig::GMPXX fmt::fmt
  nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads)

# sim/rtl: the Verilog in the loop: design directories, the embedded templates, Verilator
# builds (its runtime once per installation), the RTL controller and cosim, the SPI controller.
add_library(shiftlaw_rtl sim/rtl/design_dir.cpp sim/rtl/rtl_template.cpp ${RTL_TEMPLATES_CPP}
  sim/rtl/verilator_harness.cpp sim/rtl/verilator_build.cpp sim/rtl/rtl_model.cpp sim/rtl/cosim.cpp
  sim/rtl/spi_frame.cpp sim/rtl/spi_wrapper.cpp sim/rtl/netlist.cpp)
target_include_directories(shiftlaw_rtl PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_rtl PUBLIC shiftlaw_sim shiftlaw_targets shiftlaw_support shiftlaw_runtime fmt::fmt
  nlohmann_json::nlohmann_json)
target_compile_definitions(shiftlaw_rtl PRIVATE SHIFTLAW_VERILATOR_ROOT="${VERILATOR_ROOT}")

# sim/verify: `shiftlaw verify`: the exact reference (GMP, MPFR), the worst-input search, the
# verilated harness against the C model and the interpreter.
add_library(shiftlaw_verify sim/verify/verify.cpp sim/verify/worst_input.cpp
  sim/verify/exact_reference.cpp sim/verify/certificate.cpp)
target_include_directories(shiftlaw_verify PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_verify PUBLIC shiftlaw_rtl shiftlaw_sim shiftlaw_targets shiftlaw_support
  shiftlaw_runtime PkgConfig::GMPXX PkgConfig::MPFR fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(shiftlaw_verify PRIVATE SHIFTLAW_CC="${CMAKE_C_COMPILER}")

# synth: yosys and nextpnr as subprocesses, the wrappers and boards, the naive baseline.
add_library(shiftlaw_synth synth/synthesize.cpp synth/serial_wrapper.cpp synth/boards.cpp
  synth/naive_baseline.cpp)
target_include_directories(shiftlaw_synth PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_synth PUBLIC shiftlaw_rtl shiftlaw_targets shiftlaw_support
  shiftlaw_runtime PkgConfig::GMPXX fmt::fmt nlohmann_json::nlohmann_json)

# trainer: RL teachers (PPO, SAC, TD3) and SINDy students, on Eigen.
add_library(shiftlaw_trainer trainer/rl/mlp.cpp trainer/rl/adam.cpp trainer/rl/normalizer.cpp
  trainer/rl/env.cpp trainer/rl/prior.cpp trainer/rl/policy.cpp trainer/rl/policy_json.cpp trainer/rl/ppo.cpp
  trainer/rl/sac.cpp trainer/rl/td3.cpp trainer/rl/twin_critics.cpp trainer/rl/fork_join.cpp trainer/rl/train.cpp trainer/rl/presets.cpp
  trainer/rl/evaluate.cpp trainer/rl/experiment.cpp trainer/rl/rollout.cpp
  trainer/sindy/dataset.cpp trainer/sindy/columns.cpp trainer/sindy/library.cpp
  trainer/sindy/optimizers.cpp trainer/sindy/quantize.cpp
  trainer/sindy/distill.cpp trainer/sindy/saturation.cpp trainer/sindy/search.cpp
  trainer/sindy/qp_step.cpp trainer/sindy/refine.cpp trainer/sindy/dagger.cpp
  trainer/sindy/local_gains.cpp)
target_include_directories(shiftlaw_trainer PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_trainer PUBLIC shiftlaw_compiler shiftlaw_sim shiftlaw_analysis Eigen3::Eigen fmt::fmt
  nlohmann_json::nlohmann_json Threads::Threads NLopt::nlopt)
# The networks are small dense matrices: let Eigen use the machine's vector units. Results are
# deterministic on one machine (the reproducibility promise), not across CPU generations.
# PUBLIC: Eigen's object layout depends on the vector width, so every translation unit that
# sees the trainer's types must agree (else: heap corruption). No FP contraction, so code
# that mirrors numpy (plants, metrics) keeps its exact rounding even where FMA exists.
option(SHIFTLAW_NATIVE_ARCH "Compile the trainer for this machine's CPU (-march=native)" ON)
set(SHIFTLAW_EIGEN_OPTIONS "")
if(SHIFTLAW_NATIVE_ARCH)
  set(SHIFTLAW_EIGEN_OPTIONS -march=native -ffp-contract=off)
endif()
target_compile_options(shiftlaw_trainer PUBLIC ${SHIFTLAW_EIGEN_OPTIONS})

# sim/analysis: a law's closed loop linearised about the plant's operating point (eigenvalues,
# margins, the rounding bound's effect). On Eigen like the trainer, so compiled as the trainer
# is: every translation unit that instantiates Eigen's templates must see one vector width.
add_library(shiftlaw_analysis sim/analysis/closed_loop.cpp sim/analysis/loop_analysis.cpp
  sim/analysis/stability_gate.cpp sim/analysis/population_stability.cpp)
target_include_directories(shiftlaw_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_analysis PUBLIC shiftlaw_sim shiftlaw_runtime shiftlaw_support
  Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json)
target_compile_options(shiftlaw_analysis PUBLIC ${SHIFTLAW_EIGEN_OPTIONS})

# pipeline: `shiftlaw run`, every stage a library call of the layers below, cached by manifest,
# and the report (one Document rendered as Markdown and as self-contained HTML).
file(GLOB pipeline_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR} pipeline/*.cpp)
add_library(shiftlaw_pipeline ${pipeline_sources})
target_include_directories(shiftlaw_pipeline PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_pipeline PUBLIC shiftlaw_compiler shiftlaw_sim shiftlaw_analysis shiftlaw_rtl
  shiftlaw_verify shiftlaw_synth shiftlaw_trainer)

# cli: the subcommands as a library (tests and the option-parsing fuzzer build the same app).
add_library(shiftlaw_cli tools/app.cpp tools/options.cpp tools/cmd_analyze.cpp tools/cmd_compile.cpp tools/cmd_verify.cpp
  tools/cmd_eval.cpp tools/cmd_cosim.cpp tools/cmd_synth.cpp tools/cmd_train.cpp tools/cmd_rollout.cpp
  tools/cmd_distill.cpp tools/cmd_run.cpp tools/plant_options.cpp)
target_include_directories(shiftlaw_cli PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shiftlaw_cli PUBLIC shiftlaw_compiler shiftlaw_sim shiftlaw_analysis shiftlaw_rtl shiftlaw_verify
  shiftlaw_synth shiftlaw_trainer shiftlaw_pipeline CLI11::CLI11)

add_executable(shiftlaw tools/shiftlaw.cpp)
target_link_libraries(shiftlaw PRIVATE shiftlaw_cli)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
if(SHIFTLAW_FUZZ)
  add_subdirectory(fuzz)
endif()
