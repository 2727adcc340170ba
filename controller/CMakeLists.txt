# ExoRecovery control library: pure C++/Eigen, no Bullet, DDS or CAN.
set(EXO_CONTROLLER_SOURCES
  src/attitude.cpp
  src/balance_detector.cpp
  src/com_estimator.cpp
  src/config.cpp
  src/controller.cpp
  src/impedance.cpp
  src/leg_kinematics.cpp
  src/lipm.cpp
  src/step_planner.cpp
  src/step_qp.cpp
  src/swing_trajectory.cpp)
add_library(exo_controller ${EXO_CONTROLLER_SOURCES})
add_library(exo::controller ALIAS exo_controller)
target_include_directories(exo_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_controller PUBLIC Eigen3::Eigen exo_common PRIVATE exo_warnings)
# Eigen checks every dynamic allocation against a flag the allocation test switches off.
target_compile_definitions(exo_controller PUBLIC EIGEN_RUNTIME_NO_MALLOC
                           PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")

if(EXO_BUILD_TESTS)
  add_executable(exo_controller_tests
    tests/attitude_test.cpp
    tests/balance_detector_test.cpp
    tests/config_test.cpp
    tests/controller_test.cpp
    tests/impedance_test.cpp
    tests/leg_kinematics_test.cpp
    tests/lipm_test.cpp
    tests/step_qp_test.cpp
    tests/swing_trajectory_test.cpp)
  target_link_libraries(exo_controller_tests PRIVATE exo_controller GTest::gtest GTest::gtest_main
                        exo_warnings)
  target_compile_definitions(exo_controller_tests PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_controller_tests DISCOVERY_TIMEOUT 60)

endif()
# the allocation tests replace the global operator new, which a sanitizer build must not (it
# counts and checks every allocation itself): not built there
if(EXO_BUILD_TESTS AND NOT EXO_SANITIZER)
  # the allocation test replaces the global operator new, so it is a binary of its own
  add_executable(exo_controller_alloc_test tests/allocation_test.cpp)
  target_link_libraries(exo_controller_alloc_test PRIVATE exo_controller GTest::gtest exo_warnings)
  target_compile_definitions(exo_controller_alloc_test PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_controller_alloc_test DISCOVERY_TIMEOUT 60)

  # the same test with the controller compiled with assertions on, so that Eigen's own
  # EIGEN_RUNTIME_NO_MALLOC check is live too (release builds compile eigen_assert out)
  add_executable(exo_controller_alloc_test_asserts tests/allocation_test.cpp ${EXO_CONTROLLER_SOURCES})
  target_include_directories(exo_controller_alloc_test_asserts PRIVATE include)
  target_link_libraries(exo_controller_alloc_test_asserts PRIVATE Eigen3::Eigen exo_common GTest::gtest
                        exo_warnings)
  target_compile_definitions(exo_controller_alloc_test_asserts PRIVATE EIGEN_RUNTIME_NO_MALLOC
                             EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  target_compile_options(exo_controller_alloc_test_asserts PRIVATE -UNDEBUG)
  gtest_discover_tests(exo_controller_alloc_test_asserts TEST_SUFFIX .asserts DISCOVERY_TIMEOUT 60)
endif()
