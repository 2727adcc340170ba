# libFuzzer harnesses (issue 22): every parser and protocol handler that takes input from files,
# the network or the CAN bus. Built only in the preset "fuzz" (clang-14, EXO_FUZZ=ON: every exohil
# library instrumented with address, undefined and fuzzer-no-link); ctest runs each for a fixed
# time (EXO_FUZZ_SECONDS) from its seed corpus in fuzz/corpus/NAME and the seeds fuzz/seeds/NAME
# makes from the repository's files, then on every input in
# fuzz/regressions/NAME (the crashes found, kept as tests). scripts/fuzz.sh does all of it.
set(EXO_FUZZ_SECONDS 20 CACHE STRING "How long ctest runs each fuzzer")
add_custom_target(exo_fuzzers)

function(exo_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} exo_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${EXO_BIN_DIR})
  add_dependencies(exo_fuzzers ${name})
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${name}>
                                ${CMAKE_CURRENT_SOURCE_DIR} ${EXO_FUZZ_SECONDS})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
                       ENVIRONMENT "EXO_CONTROLLER_CONFIG=${EXO_MODELS_DIR}/controller.yaml")
endfunction()

exo_fuzzer(fuzz_plan_lines exo_plan_lines)
exo_fuzzer(fuzz_yaml_loaders exo_scenario_support exo_hil)
exo_fuzzer(fuzz_candump exo_hil)
exo_fuzzer(fuzz_can exo_hil)
target_include_directories(fuzz_can PRIVATE ${CMAKE_SOURCE_DIR}/hil/tests)
exo_fuzzer(fuzz_cdr exo_msgs)
exo_fuzzer(fuzz_monitor exo_monitor)
