# planner/: the planning side. One folder per binary, named after it:
#   app/                the application layer shared by `apiary` and `apiary-planner`
#                       (plan files and JSON results, progress, parallel runs, run options)
#   apiary/             `apiary`, the offline command (plan, evaluate, compare, reproduce, ...)
#   apiary-planner/     the planner process (role: Planner)
#   apiary-worker/      an evaluation worker of the farm (role: Worker)
#   apiary-demo/        the demo launcher: a whole swarm on loopback (role: Demo)
#   apiary-station/     a minimal ground station (role: Station)
#   apiary-farm-bench/  the farm throughput benchmark
add_library(apiary_app app/src/result_json.cpp app/src/finish_plan.cpp app/src/progress.cpp app/src/run_options.cpp app/src/bench_support.cpp
            app/src/runs.cpp)
target_include_directories(apiary_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app/include)
target_compile_definitions(apiary_app PRIVATE APIARY_VERSION="${PROJECT_VERSION}")
target_link_libraries(apiary_app PUBLIC apiary_core apiary_yaml nlohmann_json::nlohmann_json CLI11::CLI11
                      PRIVATE apiary_warnings)

add_executable(apiary apiary/main.cpp apiary/plan_command.cpp apiary/functions_command.cpp
               apiary/bench_command.cpp apiary/compare_command.cpp apiary/reproduce_command.cpp
               apiary/reproduce_formation.cpp apiary/plan_file_commands.cpp
               apiary/scenario_commands.cpp)
target_link_libraries(apiary PRIVATE apiary_app apiary_process CLI11::CLI11 apiary_warnings)
target_compile_definitions(apiary PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                                          APIARY_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")

# The service roles are libraries, so that tests can drive them without starting processes.
add_library(apiary_worker_role apiary-worker/worker.cpp)
target_include_directories(apiary_worker_role PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apiary-worker)
target_link_libraries(apiary_worker_role PUBLIC apiary_dds PRIVATE apiary_warnings)
add_executable(apiary-worker apiary-worker/main.cpp)
target_link_libraries(apiary-worker PRIVATE apiary_worker_role apiary_process CLI11::CLI11 apiary_warnings)

add_library(apiary_planner_role apiary-planner/planner.cpp apiary-planner/tracker.cpp)
target_include_directories(apiary_planner_role PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apiary-planner)
target_link_libraries(apiary_planner_role PUBLIC apiary_dds apiary_app PRIVATE apiary_warnings)
add_executable(apiary-planner apiary-planner/main.cpp)
target_link_libraries(apiary-planner PRIVATE apiary_planner_role apiary_process CLI11::CLI11 apiary_warnings)

add_library(apiary_demo_role apiary-demo/demo.cpp)
target_include_directories(apiary_demo_role PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apiary-demo)
target_link_libraries(apiary_demo_role PUBLIC apiary_dds apiary_app apiary_process PRIVATE apiary_warnings)
target_compile_definitions(apiary_demo_role PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                                                   APIARY_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
add_executable(apiary-demo apiary-demo/main.cpp)
target_link_libraries(apiary-demo PRIVATE apiary_demo_role CLI11::CLI11 apiary_warnings)
target_compile_definitions(apiary-demo PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# The live view's page is compiled into the binary (cmake/embed_text.cmake): no file to
# install, no external resource.
find_package(Boost 1.74 REQUIRED)
set(APIARY_LIVE_PAGE ${CMAKE_CURRENT_SOURCE_DIR}/apiary-station/web/live.html)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/live_page.cpp
  COMMAND ${CMAKE_COMMAND} -DINPUT=${APIARY_LIVE_PAGE} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/live_page.cpp
          -DNAMESPACE=apiary::service -DFUNCTION=LivePage -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${APIARY_LIVE_PAGE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the live view's page"
  VERBATIM)
add_library(apiary_station_role apiary-station/station.cpp apiary-station/sample_json.cpp
            apiary-station/tap.cpp apiary-station/recorder.cpp apiary-station/live_server.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/live_page.cpp)
target_include_directories(apiary_station_role PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apiary-station)
target_link_libraries(apiary_station_role PUBLIC apiary_dds nlohmann_json::nlohmann_json
                      PRIVATE Boost::headers Threads::Threads apiary_warnings)
add_executable(apiary-station apiary-station/main.cpp)
target_link_libraries(apiary-station PRIVATE apiary_station_role apiary_yaml apiary_process CLI11::CLI11
                      apiary_warnings)
target_compile_definitions(apiary-station PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(apiary-farm-bench apiary-farm-bench/main.cpp)
target_link_libraries(apiary-farm-bench PRIVATE apiary_dds apiary_app apiary_process CLI11::CLI11 apiary_warnings)
target_compile_definitions(apiary-farm-bench PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
