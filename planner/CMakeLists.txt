# Application layer: JSON results, progress, the offline `apiary` command.
add_library(apiary_app app/src/result_json.cpp app/src/progress.cpp app/src/run_options.cpp app/src/bench_support.cpp
            app/src/runs.cpp)
target_include_directories(apiary_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app/include)
target_link_libraries(apiary_app PUBLIC apiary_core apiary_config nlohmann_json::nlohmann_json CLI11::CLI11
                      PRIVATE apiary_warnings)

add_executable(apiary cli/main.cpp cli/plan_command.cpp cli/functions_command.cpp
               cli/bench_command.cpp cli/compare_command.cpp cli/reproduce_command.cpp
               cli/reproduce_formation.cpp)
target_link_libraries(apiary PRIVATE apiary_app CLI11::CLI11 apiary_warnings)
target_compile_definitions(apiary PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                                          APIARY_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")

# The DDS service processes.
add_executable(apiary-worker service/worker_main.cpp)
target_link_libraries(apiary-worker PRIVATE apiary_dds CLI11::CLI11 apiary_warnings)

add_executable(apiary-planner service/planner_main.cpp)
target_link_libraries(apiary-planner PRIVATE apiary_dds apiary_app CLI11::CLI11 apiary_warnings)

add_library(apiary_process service/process.cpp)
target_include_directories(apiary_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/service)
target_link_libraries(apiary_process PRIVATE apiary_warnings)

add_executable(apiary-demo service/demo_main.cpp)
target_link_libraries(apiary-demo PRIVATE apiary_dds apiary_app apiary_process CLI11::CLI11 apiary_warnings)
target_compile_definitions(apiary-demo PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(apiary-station service/station_main.cpp)
target_link_libraries(apiary-station PRIVATE apiary_dds CLI11::CLI11 apiary_warnings)

add_executable(apiary-farm-bench service/farm_bench_main.cpp)
target_link_libraries(apiary-farm-bench PRIVATE apiary_dds apiary_app apiary_process CLI11::CLI11 apiary_warnings)
target_compile_definitions(apiary-farm-bench PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
