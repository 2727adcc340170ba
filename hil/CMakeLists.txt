# HIL over CAN: the bus interface with its SocketCAN and user-space back-ends, candump logs, the
# CANopen master (CiA 301) for CiA 402 drives, the joint map, and exo_drive_emu, a drive on any
# bus for tests and for benches without the real one. No Fast DDS here: the controller's CAN
# back-ends (controller/apps/exo_controller.cpp) join the two.
add_library(exo_hil
  src/can_bus.cpp
  src/socketcan_bus.cpp
  src/udp_bus.cpp
  src/candump.cpp
  src/canopen.cpp
  src/sdo.cpp
  src/drive_emulator.cpp
  src/drive_emulator_od.cpp
  src/master.cpp
  src/master_bringup.cpp
  src/joint_map.cpp
  src/drive_profile.cpp
  src/replay.cpp
  src/drive_backend.cpp)
add_library(exo::hil ALIAS exo_hil)
target_include_directories(exo_hil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(exo_hil PUBLIC exo_common Threads::Threads PRIVATE exo_warnings)

if(EXO_BUILD_TESTS)
  add_executable(exo_hil_tests tests/bus_test.cpp tests/sdo_test.cpp tests/master_test.cpp
                               tests/joint_map_test.cpp)
  # the allocation counter replaces the global operator new: not in a sanitizer build
  if(NOT EXO_SANITIZER)
    target_sources(exo_hil_tests PRIVATE tests/alloc_test.cpp)
  endif()
  target_link_libraries(exo_hil_tests PRIVATE exo_hil exo_controller GTest::gtest GTest::gtest_main
                        exo_warnings)
  target_compile_definitions(exo_hil_tests PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_hil_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  # the master against the strict emulation of each drive profile (../shared/DRIVES.md), and the
  # replay of recorded candump logs (tests/candump): ctest -R strict
  add_executable(exo_hil_strict_tests tests/strict_test.cpp tests/replay_test.cpp)
  target_link_libraries(exo_hil_strict_tests PRIVATE exo_hil exo_controller GTest::gtest
                        GTest::gtest_main exo_warnings)
  target_compile_definitions(exo_hil_strict_tests
                             PRIVATE EXO_HIL_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests")
  gtest_discover_tests(exo_hil_strict_tests TEST_PREFIX "strict:" DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 120)

  # against the real Linux CAN stack: this host's kernel has none, so the tests run in a small
  # qemu VM with vcan0 (tests/vcan/run_in_vm.sh; scripts/vcan_vm_setup.sh prepares its kernel);
  # skipped (77) when that is not prepared. It takes both cores while it runs.
  add_executable(exo_hil_vcan_tests tests/vcan_test.cpp)
  target_link_libraries(exo_hil_vcan_tests PRIVATE exo_hil GTest::gtest GTest::gtest_main
                        exo_warnings)
  add_test(NAME exo_hil_vcan_vm
           COMMAND ${CMAKE_SOURCE_DIR}/tests/vcan/run_in_vm.sh --timeout 300
                   --out ${CMAKE_CURRENT_BINARY_DIR}/exo_hil_vcan_vm.log
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests/can_in_vm.sh
                   $<TARGET_FILE:exo_hil_vcan_tests> $<TARGET_FILE:exo_drive_emu>)
  set_tests_properties(exo_hil_vcan_vm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400 PROCESSORS 2)
endif()
