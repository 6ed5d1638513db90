# YAML configuration -> the core's plain structs; the core's rules, reported with file and line.
add_library(apiary_yaml src/yaml_reader.cpp src/scenario_yaml.cpp src/optimizer_yaml.cpp)
target_include_directories(apiary_yaml PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(apiary_yaml PUBLIC apiary_core PRIVATE yaml-cpp $<BUILD_INTERFACE:apiary_warnings>)
set_target_properties(apiary_yaml PROPERTIES EXPORT_NAME yaml POSITION_INDEPENDENT_CODE ON)
add_library(Apiary::yaml ALIAS apiary_yaml)
