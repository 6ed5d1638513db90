# YAML configuration -> the core's plain structs, validated with file and line.
add_library(apiary_config src/yaml_reader.cpp src/scenario_yaml.cpp src/optimizer_yaml.cpp)
target_include_directories(apiary_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(apiary_config PUBLIC apiary_core PRIVATE yaml-cpp apiary_warnings)
