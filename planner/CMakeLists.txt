# Application layer: JSON results, progress, the offline `apiary` command.
add_library(apiary_app app/src/result_json.cpp app/src/progress.cpp)
target_include_directories(apiary_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app/include)
target_link_libraries(apiary_app PUBLIC apiary_core apiary_config nlohmann_json::nlohmann_json
                      PRIVATE apiary_warnings)

add_executable(apiary cli/main.cpp cli/plan_command.cpp cli/functions_command.cpp
               cli/bench_command.cpp cli/run_options.cpp)
target_link_libraries(apiary PRIVATE apiary_app CLI11::CLI11 apiary_warnings)
