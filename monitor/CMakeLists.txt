# Live monitoring and recording: the MCAP writer, the topics as named signals, the dashboard and
# Foxglove servers (Boost.Beast), exo_monitor and its bundled dashboard (monitor/web: TypeScript
# and uPlot from npm, bundled by esbuild at build time).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

add_library(exo_monitor src/mcap_writer.cpp src/topics.cpp src/recording.cpp src/server.cpp
                        src/access.cpp src/foxglove_scene.cpp)
add_library(exo::monitor ALIAS exo_monitor)
target_include_directories(exo_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(exo_monitor SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
target_link_libraries(exo_monitor PUBLIC exo_dds PRIVATE exo_sim nlohmann_json::nlohmann_json
                      Threads::Threads exo_warnings)

# the JSON Schemas of foxglove.FrameTransforms and foxglove.SceneUpdate, from npm's
# @foxglove/schemas (monitor/web/node_modules), as foxglove_schemas.hpp; without the package the
# two Foxglove channels are not offered
set(EXO_FOXGLOVE_SCHEMAS_HPP ${CMAKE_CURRENT_BINARY_DIR}/generated/foxglove_schemas.hpp)
set(EXO_FOXGLOVE_SCHEMAS_PKG ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/@foxglove/schemas)
find_program(EXO_NODE node)
if(EXO_NODE AND EXISTS ${EXO_FOXGLOVE_SCHEMAS_PKG}/package.json)
  add_custom_command(
    OUTPUT ${EXO_FOXGLOVE_SCHEMAS_HPP}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
    COMMAND ${EXO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/tools/foxglove_schemas.mjs
            ${EXO_FOXGLOVE_SCHEMAS_HPP}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/tools/foxglove_schemas.mjs
            ${EXO_FOXGLOVE_SCHEMAS_PKG}/package.json
    COMMENT "@foxglove/schemas: the FrameTransforms and SceneUpdate JSON Schemas"
    VERBATIM)
else()
  message(WARNING "monitor/web/node_modules/@foxglove/schemas is missing (run scripts/setup.sh): "
                  "exo_monitor offers no Foxglove 3D channels (sim/frames, sim/scene)")
  # (written only when it changes: no rebuild on every configure)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/foxglove_schemas_none.hpp
       "#pragma once\nnamespace exo::monitor {\n"
       "inline constexpr const char* kFoxgloveSchemasVersion = \"\";\n"
       "inline constexpr const char* kFoxgloveFrameTransformsJsonSchema = \"\";\n"
       "inline constexpr const char* kFoxgloveSceneUpdateJsonSchema = \"\";\n}\n")
  configure_file(${CMAKE_CURRENT_BINARY_DIR}/foxglove_schemas_none.hpp ${EXO_FOXGLOVE_SCHEMAS_HPP}
                 COPYONLY)
endif()
target_sources(exo_monitor PRIVATE ${EXO_FOXGLOVE_SCHEMAS_HPP})
target_include_directories(exo_monitor PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# the dashboard: monitor/web bundled into the build's monitor/www (node_modules from npm ci in
# scripts/setup.sh; nothing is fetched at build or run time)
set(EXO_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(EXO_WWW_DIR ${CMAKE_CURRENT_BINARY_DIR}/www)
set(EXO_WWW_DIR ${EXO_WWW_DIR} PARENT_SCOPE)  # for exo_monitor (apps/)
set(EXO_ESBUILD ${EXO_WEB_DIR}/node_modules/esbuild/bin/esbuild)
# every package of package.json installed (node_modules older than a new dependency: setup.sh again)
set(EXO_WEB_MISSING "")
file(READ ${EXO_WEB_DIR}/package.json EXO_WEB_PACKAGE)
string(JSON EXO_WEB_DEPS ERROR_VARIABLE EXO_WEB_DEPS_ERROR LENGTH "${EXO_WEB_PACKAGE}" dependencies)
if(NOT EXO_WEB_DEPS_ERROR AND EXO_WEB_DEPS GREATER 0)
  math(EXPR EXO_WEB_LAST "${EXO_WEB_DEPS} - 1")
  foreach(i RANGE ${EXO_WEB_LAST})
    string(JSON EXO_WEB_DEP MEMBER "${EXO_WEB_PACKAGE}" dependencies ${i})
    if(NOT EXISTS ${EXO_WEB_DIR}/node_modules/${EXO_WEB_DEP}/package.json)
      list(APPEND EXO_WEB_MISSING ${EXO_WEB_DEP})
    endif()
  endforeach()
endif()
if(EXISTS ${EXO_ESBUILD} AND EXO_WEB_MISSING)
  message(WARNING "monitor/web/node_modules lacks ${EXO_WEB_MISSING} (run scripts/setup.sh): "
                  "exo_monitor is built without its dashboard")
elseif(EXISTS ${EXO_ESBUILD})
  file(GLOB EXO_WEB_SOURCES CONFIGURE_DEPENDS ${EXO_WEB_DIR}/src/*)
  add_custom_command(
    OUTPUT ${EXO_WWW_DIR}/app.js ${EXO_WWW_DIR}/app.css ${EXO_WWW_DIR}/index.html
    COMMAND ${CMAKE_COMMAND} -E make_directory ${EXO_WWW_DIR}
    COMMAND ${EXO_ESBUILD} ${EXO_WEB_DIR}/src/main.ts --bundle --minify --sourcemap
            --target=es2020 --log-level=warning --outfile=${EXO_WWW_DIR}/app.js
    COMMAND ${CMAKE_COMMAND} -E copy ${EXO_WEB_DIR}/src/index.html ${EXO_WWW_DIR}/index.html
    DEPENDS ${EXO_WEB_SOURCES}
    WORKING_DIRECTORY ${EXO_WEB_DIR}
    COMMENT "esbuild: bundling the dashboard (monitor/web) into ${EXO_WWW_DIR}"
    VERBATIM)
  add_custom_target(exo_dashboard ALL DEPENDS ${EXO_WWW_DIR}/app.js)
else()
  message(WARNING "monitor/web/node_modules is missing (run scripts/setup.sh): exo_monitor is "
                  "built without its dashboard")
endif()

if(EXO_BUILD_TESTS)
  add_executable(exo_monitor_tests tests/mcap_test.cpp tests/monitor_test.cpp
                                   tests/foxglove_scene_test.cpp)
  target_include_directories(exo_monitor_tests SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
  target_link_libraries(exo_monitor_tests PRIVATE exo_monitor exo_sim nlohmann_json::nlohmann_json
                        GTest::gtest GTest::gtest_main exo_warnings)
  gtest_discover_tests(exo_monitor_tests DISCOVERY_TIMEOUT 60)
  # read back by the official MCAP reader, @mcap/core (npm, installed by scripts/setup.sh into
  # monitor/tests/node); skipped (77) without Node.js or the package
  add_executable(exo_mcap_sample tests/mcap_sample.cpp)
  target_link_libraries(exo_mcap_sample PRIVATE exo_monitor exo_warnings)
  add_test(NAME exo_mcap_official_reader
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/mcap_reader_test.sh $<TARGET_FILE:exo_mcap_sample>
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests/node)
  set_tests_properties(exo_mcap_official_reader PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
  # exo_monitor against a real-time loop with the official clients (Node.js, monitor/tests/node):
  # serial, as the loop's timing is part of what they check; the screenshot and the processes'
  # logs are kept in monitor/artifacts/ of the build
  foreach(mode browser foxglove bad_input 3d)
    set(name exo_monitor_${mode})
    if(mode STREQUAL "bad_input")
      set(name exo_monitor_bad_input_dashboard_and_foxglove)
    endif()
    add_test(NAME ${name}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/monitor_live_test.sh ${mode} ${CMAKE_BINARY_DIR}
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/node ${EXO_MODELS_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${mode})
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240 RUN_SERIAL TRUE)
  endforeach()
  set_tests_properties(exo_monitor_browser PROPERTIES
                       ATTACHED_FILES ${CMAKE_CURRENT_BINARY_DIR}/artifacts/browser/dashboard.png)
endif()
