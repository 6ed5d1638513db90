# YAML configuration -> the core's plain structs; the core's rules, reported with file and line.
add_library(apiary_yaml src/yaml_reader.cpp src/scenario_yaml.cpp src/optimizer_yaml.cpp)
target_include_directories(apiary_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(apiary_yaml PUBLIC apiary_core PRIVATE yaml-cpp apiary_warnings)
