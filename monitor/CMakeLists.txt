# Live monitoring and recording (issue 6, in progress): the MCAP writer so far.
add_library(exo_monitor src/mcap_writer.cpp)
add_library(exo::monitor ALIAS exo_monitor)
target_include_directories(exo_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_monitor PRIVATE exo_warnings)

if(EXO_BUILD_TESTS)
  add_executable(exo_monitor_tests tests/mcap_test.cpp)
  target_link_libraries(exo_monitor_tests PRIVATE exo_monitor GTest::gtest GTest::gtest_main
                        exo_warnings)
  gtest_discover_tests(exo_monitor_tests DISCOVERY_TIMEOUT 60)
  # read back by the official MCAP reader, @mcap/core (npm, installed by scripts/setup.sh into
  # monitor/tests/node); skipped (77) without Node.js or the package
  add_executable(exo_mcap_sample tests/mcap_sample.cpp)
  target_link_libraries(exo_mcap_sample PRIVATE exo_monitor exo_warnings)
  add_test(NAME exo_mcap_official_reader
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/mcap_reader_test.sh $<TARGET_FILE:exo_mcap_sample>
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests/node)
  set_tests_properties(exo_mcap_official_reader PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
