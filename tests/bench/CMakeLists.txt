# The benchmarks, built into bin/ beside the programs (build/<preset>/bin/exo_*_bench).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${EXO_BIN_DIR})

add_executable(exo_controller_bench controller_bench.cpp)
target_link_libraries(exo_controller_bench PRIVATE exo_controller benchmark::benchmark exo_warnings)
target_compile_definitions(exo_controller_bench PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")

# A short run as a test: the benchmark builds and runs; its figures are read, never asserted.
if(EXO_BUILD_TESTS)
  add_test(NAME exo_controller_bench_smoke
           COMMAND exo_controller_bench --benchmark_min_time=0.01)
endif()

add_executable(exo_sim_bench sim_bench.cpp)
target_link_libraries(exo_sim_bench PRIVATE exo_sim exo_controller benchmark::benchmark exo_warnings)
target_compile_definitions(exo_sim_bench PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
# MuJoCo stepping the same human, the reference of issue 26's goals (libmujoco-dev from Debian,
# installed by scripts/setup.sh; a benchmark dependency only: without it the reference is left out)
# (the library and header, not Debian's mujoco::mujoco target: it names /usr/include/libqhull_r,
# which libmujoco-dev does not install)
find_library(EXO_MUJOCO_LIBRARY mujoco)
find_path(EXO_MUJOCO_INCLUDE mujoco/mujoco.h)
if(EXO_MUJOCO_LIBRARY AND EXO_MUJOCO_INCLUDE)
  target_link_libraries(exo_sim_bench PRIVATE ${EXO_MUJOCO_LIBRARY})
  target_include_directories(exo_sim_bench SYSTEM PRIVATE ${EXO_MUJOCO_INCLUDE})
  target_compile_definitions(exo_sim_bench PRIVATE EXO_HAVE_MUJOCO=1)
  if(EXO_BUILD_TESTS)
    # the reference converts, stands on its feet, stays stable and prints its figure (read, never
    # asserted)
    add_test(NAME exo_sim_bench_mujoco_smoke
             COMMAND exo_sim_bench --benchmark_filter=MuJoCo --benchmark_min_time=0.01)
    set_tests_properties(exo_sim_bench_mujoco_smoke PROPERTIES
                         PASS_REGULAR_EXPRESSION "MuJoCo human alone: [0-9.]+x real time")
  endif()
else()
  message(STATUS "libmujoco-dev not found: exo_sim_bench without its MuJoCo reference")
endif()
if(EXO_BUILD_TESTS)
  add_test(NAME exo_sim_bench_smoke COMMAND exo_sim_bench --benchmark_min_time=0.01
                                                          --benchmark_filter=BM_ClosedLoopHumanAndExo$)
endif()

add_executable(exo_dds_bench dds_bench.cpp)
target_link_libraries(exo_dds_bench PRIVATE exo_dds exo_version exo_warnings)
if(EXO_BUILD_TESTS)
  add_test(NAME exo_dds_bench_smoke COMMAND exo_dds_bench --samples 50 --domain 231)
endif()

# the loop over DDS against the in-process loop: tests/bench/loop_bench.sh BIN_DIR MODELS_DIR
if(EXO_BUILD_TESTS)
  add_test(NAME exo_loop_bench_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/loop_bench.sh
                                             ${EXO_BIN_DIR} ${EXO_MODELS_DIR} 1 1)
  set_tests_properties(exo_loop_bench_smoke PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# the CAN back-end: bus load, the master's CPU time per cycle, RPDO -> TPDO round trips
add_executable(exo_can_bench can_bench.cpp)
target_link_libraries(exo_can_bench PRIVATE exo_hil exo_version exo_warnings)
if(EXO_BUILD_TESTS)
  add_test(NAME exo_can_bench_smoke COMMAND exo_can_bench --cycles 200 --round-trips 50)
endif()

# what watching costs the loop: tests/bench/monitor_bench.sh BUILD_DIR MODELS_DIR NODE_DIR
if(EXO_BUILD_TESTS)
  add_test(NAME exo_monitor_bench_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/monitor_bench.sh ${CMAKE_BINARY_DIR} ${EXO_MODELS_DIR}
                   ${CMAKE_SOURCE_DIR}/monitor/tests/node 1 3)
  set_tests_properties(exo_monitor_bench_smoke PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                       SKIP_RETURN_CODE 77)
endif()
