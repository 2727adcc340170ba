# Shared helpers of every exohil library: the validating YAML reader.
add_library(exo_common src/yaml_reader.cpp)
add_library(exo::common ALIAS exo_common)
target_include_directories(exo_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(exo_common PUBLIC yaml-cpp PRIVATE exo_warnings)
