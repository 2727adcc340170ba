# Physics of a person wearing the exoskeleton: Bullet (double precision) multibodies from URDF.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

add_library(exo_sim
  src/models.cpp
  src/multibody.cpp
  src/sim_config.cpp
  src/simulator.cpp
  src/actuators.cpp
  src/cuffs.cpp
  src/sensors.cpp
  src/world.cpp
  src/joint_damper.cpp
  src/end_stop.cpp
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

if(EXO_BUILD_TESTS)
  add_executable(exo_sim_tests
    tests/human_leg_test.cpp
    tests/interaction_test.cpp
    tests/sim_config_test.cpp
    tests/physics_test.cpp
    tests/end_stop_test.cpp)
  target_link_libraries(exo_sim_tests PRIVATE exo_sim GTest::gtest GTest::gtest_main exo_warnings)
  target_compile_definitions(exo_sim_tests PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_sim_tests DISCOVERY_TIMEOUT 60)
  # the virtual human: geometry and statics, and HUMAN_MODEL.md's T1-T6 on the whole body
  add_executable(exo_human_tests tests/human_test.cpp tests/human_stepping_test.cpp)
  target_link_libraries(exo_human_tests PRIVATE exo_sim GTest::gtest GTest::gtest_main exo_warnings)
  target_compile_definitions(exo_human_tests PRIVATE EXO_MODELS_DIR="${EXO_MODELS_DIR}")
  gtest_discover_tests(exo_human_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endif()
