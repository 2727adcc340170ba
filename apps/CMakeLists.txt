# The programs and the loop glue they share (scenario files, the recorder, sweeps, the command
# line, run logs, the hardware bridge, the truth as a DDS message). The top of the house: apps ->
# {monitor, dds, hil, sim} -> {controller, common}. Every program is built into
# ${CMAKE_BINARY_DIR}/bin (EXO_BIN_DIR), e.g. build/release/bin/exo_scenario.

# A program of exohil: linked with the warnings and the version, built into bin/.
function(exo_program target)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${EXO_BIN_DIR})
  target_link_libraries(${target} PRIVATE exo_version exo_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

# the scenario file and the run's logs and summary: shared by exo_scenario and the DDS processes
add_library(exo_scenario_support STATIC scenario.cpp recorder.cpp step_metrics.cpp scenario_run.cpp
                                        run_pool.cpp sweep_spec.cpp sweep_results.cpp sweep.cpp
                                        sweep_merge.cpp capture.cpp check.cpp)
target_include_directories(exo_scenario_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(exo_scenario_support PUBLIC exo_sim exo_controller exo_common
                      nlohmann_json::nlohmann_json PRIVATE exo_warnings)

# the simulator's truth as a DDS message: here, as sim/ never depends on DDS
add_library(exo_sim_dds STATIC truth_msg.cpp)
target_include_directories(exo_sim_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(exo_sim_dds PUBLIC exo_sim exo_dds PRIVATE exo_warnings)

# the IDL text for the MCAP schemas of exo_record --mcap and exo_monitor (regenerated when the IDL
# changes)
file(READ ${CMAKE_SOURCE_DIR}/idl/exo_msgs.idl EXO_IDL_TEXT)
configure_file(idl_text.hpp.in ${CMAKE_BINARY_DIR}/generated/idl_text/exo_idl_text.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/exo_msgs.idl)
# the logs of a run that arrives over DDS: exo_record and exo_monitor --csv
add_library(exo_run_log STATIC run_log.cpp)
target_include_directories(exo_run_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(exo_run_log PUBLIC exo_scenario_support exo_sim_dds PRIVATE exo_hil
                      exo_warnings)

add_executable(exo_scenario exo_scenario.cpp)
exo_program(exo_scenario)
target_link_libraries(exo_scenario PRIVATE exo_scenario_support)

add_executable(exo_model exo_model.cpp)
exo_program(exo_model)
target_link_libraries(exo_model PRIVATE exo_sim)

# exo_plan's JSON Lines engine: a library, so that fuzz/ can feed it
add_library(exo_plan_lines STATIC plan_lines.cpp)
target_include_directories(exo_plan_lines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(exo_plan_lines PUBLIC exo_controller nlohmann_json::nlohmann_json
                      PRIVATE exo_warnings)
add_executable(exo_plan exo_plan.cpp)
exo_program(exo_plan)
target_link_libraries(exo_plan PRIVATE exo_plan_lines)

# the processes of the loop on DDS (the target exo_sim is the library: the program's target is
# exo_sim_app, its file exo_sim; the same for exo_controller and exo_monitor)
add_executable(exo_sim_app exo_sim.cpp)
set_target_properties(exo_sim_app PROPERTIES OUTPUT_NAME exo_sim)
exo_program(exo_sim_app)
target_link_libraries(exo_sim_app PRIVATE exo_scenario_support exo_sim_dds)

add_executable(exo_controller_app exo_controller.cpp)
set_target_properties(exo_controller_app PROPERTIES OUTPUT_NAME exo_controller)
exo_program(exo_controller_app)
target_link_libraries(exo_controller_app PRIVATE exo_scenario_support exo_dds exo_hil)

add_executable(exo_record exo_record.cpp)
exo_program(exo_record)
target_include_directories(exo_record PRIVATE ${CMAKE_BINARY_DIR}/generated/idl_text)
target_link_libraries(exo_record PRIVATE exo_run_log exo_monitor)

add_executable(exo_push exo_push.cpp)
exo_program(exo_push)
target_link_libraries(exo_push PRIVATE exo_dds)

add_executable(exo_drive_emu exo_drive_emu.cpp)
exo_program(exo_drive_emu)
target_link_libraries(exo_drive_emu PRIVATE exo_hil exo_dds)
add_executable(exo_drive_check exo_drive_check.cpp)
exo_program(exo_drive_check)
target_link_libraries(exo_drive_check PRIVATE exo_hil exo_dds)

add_executable(exo_monitor_app exo_monitor.cpp monitor_setup.cpp)
set_target_properties(exo_monitor_app PROPERTIES OUTPUT_NAME exo_monitor)
exo_program(exo_monitor_app)
target_include_directories(exo_monitor_app PRIVATE ${CMAKE_BINARY_DIR}/generated/idl_text)
target_link_libraries(exo_monitor_app PRIVATE exo_monitor exo_run_log exo_hil
                      nlohmann_json::nlohmann_json)
target_compile_definitions(exo_monitor_app PRIVATE EXO_MONITOR_WWW_DIR="${EXO_WWW_DIR}")
if(TARGET exo_dashboard)
  add_dependencies(exo_monitor_app exo_dashboard)
endif()

if(EXO_BUILD_TESTS)
  add_executable(exo_recorder_msg_test tests/recorder_msg_test.cpp)
  target_link_libraries(exo_recorder_msg_test PRIVATE exo_scenario_support exo_sim_dds GTest::gtest
                        GTest::gtest_main exo_warnings)
  target_compile_definitions(exo_recorder_msg_test PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_recorder_msg_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  add_executable(exo_sweep_tests tests/sweep_test.cpp)
  target_link_libraries(exo_sweep_tests PRIVATE exo_scenario_support GTest::gtest GTest::gtest_main
                        exo_warnings)
  target_compile_definitions(exo_sweep_tests PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_sweep_tests DISCOVERY_TIMEOUT 60)
  # sweep, resume, shards and merge, capturability map and its plot (ctest name: sweep)
  add_test(NAME exo_scenario_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_test.sh
                                           $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR}
                                           ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_scenario_sweep PROPERTIES TIMEOUT 600)
  # shards sharing one --out: many processes at once into one folder, over and over
  add_test(NAME exo_scenario_sweep_shared
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_shared_test.sh
                   $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR})
  set_tests_properties(exo_scenario_sweep_shared PROPERTIES TIMEOUT 600)
  # scripts/slurm_sweep.sh on a real one-node Slurm started in a temporary folder (root only)
  add_test(NAME exo_slurm_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/slurm_test.sh
                                        $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR}
                                        ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_slurm_sweep PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  # the runs' animations (scripts/animate_run.py, ffmpeg): MP4s that decode and last the run
  add_test(NAME exo_run_animation COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/animation_test.sh
                                          $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR}
                                          ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_run_animation PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  # the paper's reproductions (scripts/plot_paper.py, scripts/reproduce.sh) on small sweeps
  add_test(NAME exo_paper_reproduction COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/paper_test.sh
                                               $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR}
                                               ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_paper_reproduction PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  # the virtual human's validation report on small sweeps (scripts/plot_human.py)
  add_test(NAME exo_human_report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/human_report_test.sh
                                         $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR}
                                         ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_human_report PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  # the push grids' report (scripts/plot_grid.py) on grids with planted exceptions
  add_test(NAME exo_grid_report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/grid_report_test.sh
                                        ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_grid_report PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  # the controller's rules compared (scripts/rules_table.py) on a 2-run sweep
  add_test(NAME exo_rules_table COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/rules_table_test.sh
                                        $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR}
                                        ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_rules_table PROPERTIES TIMEOUT 120)
  # two modes paired by seed, McNemar's exact test (scripts/seed_pairs.py): planted, a 4-run sweep
  add_test(NAME exo_seed_pairs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/seed_pairs_test.sh
                                       $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR}
                                       ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_seed_pairs PROPERTIES TIMEOUT 120)
  add_test(NAME exo_scenario_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/exo_scenario_test.sh
                                         $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR})
  set_tests_properties(exo_scenario_cli PROPERTIES TIMEOUT 600)
  add_test(NAME exo_model_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/exo_model_test.sh
                                      $<TARGET_FILE:exo_model> ${EXO_MODELS_DIR})
  add_test(NAME exo_plan_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/exo_plan_cli_test.sh
                                     $<TARGET_FILE:exo_plan> ${EXO_MODELS_DIR})
  # the processes on DDS; serial: the real-time cases measure ticks, and a parallel build or test
  # would take their CPU
  add_test(NAME exo_dds_loop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/dds_loop_test.sh
                                     ${EXO_BIN_DIR} ${EXO_MODELS_DIR})
  set_tests_properties(exo_dds_loop PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # DDS-Security: the keystore tool, the secure lockstep loop = in-process, a secure push, and a
  # bad keystore named (issue 22)
  add_test(NAME exo_dds_secure_loop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/secure_loop_test.sh
                                            ${EXO_BIN_DIR} ${EXO_MODELS_DIR} ${CMAKE_SOURCE_DIR}/scripts)
  set_tests_properties(exo_dds_secure_loop PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  add_test(NAME run_sh_main_job COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_sh_test.sh
                                       ${EXO_BIN_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(run_sh_main_job PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # the CAN back-ends in the real-time loop, processes on the user-space bus; serial: real time
  add_test(NAME exo_hil_can_loop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/can_loop_test.sh
                                         ${EXO_BIN_DIR} ${EXO_MODELS_DIR})
  set_tests_properties(exo_hil_can_loop PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  # exo_drive_check (the first-time bench checks) against the strict drive emulations
  add_test(NAME exo_drive_check_strict COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/drive_check_test.sh
                                               ${EXO_BIN_DIR} ${EXO_MODELS_DIR})
  set_tests_properties(exo_drive_check_strict PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  # exo_scenario check: verdicts, exit codes and the JUnit report
  add_test(NAME exo_scenario_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_test.sh
                                           $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR})
  set_tests_properties(exo_scenario_check PROPERTIES TIMEOUT 300)
  # every program and subcommand answers --help, -h and --version on stdout with exit 0
  add_test(NAME exo_programs_help COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/help_test.sh
                                          ${EXO_BIN_DIR} ${CMAKE_SOURCE_DIR}/scripts)
endif()
