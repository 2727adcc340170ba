# Physics of a person wearing the exoskeleton: Bullet (double precision) multibodies from URDF.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

add_library(exo_sim
  src/models.cpp
  src/multibody.cpp
  src/sim_config.cpp
  src/simulator.cpp
  src/world.cpp
  src/human/balance.cpp
  src/human/human.cpp
  src/human/statics.cpp
  src/human/stepping.cpp
  src/human/support.cpp)
add_library(exo::sim ALIAS exo_sim)
target_include_directories(exo_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet headers are third-party: included as system headers so our warning flags stay strict
target_include_directories(exo_sim SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
target_compile_definitions(exo_sim PUBLIC BT_USE_DOUBLE_PRECISION)
target_link_libraries(exo_sim PUBLIC Eigen3::Eigen ${BULLET_LINK_LIBRARIES} exo_common PRIVATE PkgConfig::URDFDOM
                      exo_warnings)
target_link_directories(exo_sim PUBLIC ${BULLET_LIBRARY_DIRS})
target_compile_definitions(exo_sim PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")

add_executable(exo_model apps/exo_model.cpp)
target_link_libraries(exo_model PRIVATE exo_sim exo_warnings)

# the scenario file and the run's logs and summary: shared by exo_scenario and the DDS processes
add_library(exo_scenario_support STATIC apps/scenario.cpp apps/recorder.cpp apps/step_metrics.cpp
                                        apps/scenario_run.cpp apps/sweep.cpp)
target_include_directories(exo_scenario_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(exo_scenario_support PUBLIC exo_sim exo_controller exo_common
                      nlohmann_json::nlohmann_json PRIVATE exo_warnings)

# the simulator's truth as a DDS message: with the apps, as sim/ never depends on DDS
add_library(exo_sim_dds STATIC apps/truth_msg.cpp)
target_include_directories(exo_sim_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(exo_sim_dds PUBLIC exo_sim exo_dds PRIVATE exo_warnings)

add_executable(exo_scenario apps/exo_scenario.cpp)
target_link_libraries(exo_scenario PRIVATE exo_scenario_support exo_warnings)

# the processes of the loop on DDS
# (the target exo_sim is the library: the program's target is exo_sim_app, its file exo_sim)
add_executable(exo_sim_app apps/exo_sim.cpp)
set_target_properties(exo_sim_app PROPERTIES OUTPUT_NAME exo_sim)
target_link_libraries(exo_sim_app PRIVATE exo_scenario_support exo_sim_dds exo_warnings)
# the IDL text for the MCAP schemas of exo_record --mcap (regenerated when the IDL changes)
file(READ ${CMAKE_SOURCE_DIR}/idl/exo_msgs.idl EXO_IDL_TEXT)
configure_file(apps/idl_text.hpp.in ${CMAKE_BINARY_DIR}/generated/idl_text/exo_idl_text.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/exo_msgs.idl)
# the logs of a run that arrives over DDS: exo_record and exo_monitor --csv
add_library(exo_run_log STATIC apps/run_log.cpp)
target_include_directories(exo_run_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(exo_run_log PUBLIC exo_scenario_support exo_sim_dds PRIVATE exo_hil
                      exo_warnings)
add_executable(exo_record apps/exo_record.cpp)
target_include_directories(exo_record PRIVATE ${CMAKE_BINARY_DIR}/generated/idl_text)
target_link_libraries(exo_record PRIVATE exo_run_log exo_monitor exo_warnings)
add_executable(exo_push apps/exo_push.cpp)
target_link_libraries(exo_push PRIVATE exo_dds exo_warnings)
target_include_directories(exo_push PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/apps)
# the controller's process: its source lives with the controller, its scenario loading here
add_executable(exo_controller_app ${CMAKE_SOURCE_DIR}/controller/apps/exo_controller.cpp)
set_target_properties(exo_controller_app PROPERTIES OUTPUT_NAME exo_controller)
target_link_libraries(exo_controller_app PRIVATE exo_scenario_support exo_dds exo_hil exo_warnings)

if(EXO_BUILD_TESTS)
  add_executable(exo_sim_tests
    tests/human_leg_test.cpp
    tests/interaction_test.cpp
    tests/sim_config_test.cpp
    tests/physics_test.cpp)
  target_link_libraries(exo_sim_tests PRIVATE exo_sim GTest::gtest GTest::gtest_main exo_warnings)
  target_compile_definitions(exo_sim_tests PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_sim_tests DISCOVERY_TIMEOUT 60)
  # the virtual human: geometry and statics, and HUMAN_MODEL.md's T1-T6 on the whole body
  add_executable(exo_human_tests tests/human_test.cpp)
  target_link_libraries(exo_human_tests PRIVATE exo_sim GTest::gtest GTest::gtest_main exo_warnings)
  target_compile_definitions(exo_human_tests PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_human_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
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
  add_test(NAME exo_scenario_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/exo_scenario_test.sh
                                         $<TARGET_FILE:exo_scenario> ${EXO_MODELS_DIR})
  set_tests_properties(exo_scenario_cli PROPERTIES TIMEOUT 600)
  # the processes on DDS; serial: the real-time cases measure ticks, and a parallel build or test
  # would take their CPU
  add_test(NAME exo_dds_loop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/dds_loop_test.sh
                                     $<TARGET_FILE_DIR:exo_sim_app> ${EXO_MODELS_DIR})
  set_tests_properties(exo_dds_loop PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  add_test(NAME run_sh_main_job COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_sh_test.sh
                                       $<TARGET_FILE_DIR:exo_sim_app> ${CMAKE_SOURCE_DIR})
  set_tests_properties(run_sh_main_job PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  add_test(NAME exo_model_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/exo_model_test.sh
                                      $<TARGET_FILE:exo_model> ${EXO_MODELS_DIR})
endif()
