include(GoogleTest)
add_executable(core_tests
  test_dynamics.cpp
  test_objective.cpp
  test_optimizers.cpp
  test_config.cpp
  test_cli_json.cpp
  test_batch_kernel.cpp
  test_runs.cpp
  test_certificate.cpp
)
target_link_libraries(core_tests PRIVATE apiary_app GTest::gtest_main apiary_warnings)
target_compile_definitions(core_tests PRIVATE APIARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_executable(dds_unit_tests test_dds_convert.cpp)
target_link_libraries(dds_unit_tests PRIVATE apiary_dds apiary_yaml apiary_flight GTest::gtest_main apiary_warnings)
target_compile_definitions(dds_unit_tests PRIVATE APIARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(dds_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The service roles, driven without a network.
add_executable(role_tests test_roles.cpp test_station.cpp)
target_link_libraries(role_tests PRIVATE apiary_worker_role apiary_planner_role apiary_demo_role
                      apiary_station_role apiary_yaml GTest::gtest_main apiary_warnings)
target_compile_definitions(role_tests PRIVATE APIARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(role_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_test(NAME docs_paths COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_paths.sh ${PROJECT_SOURCE_DIR})

add_test(NAME security_script COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security_script.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(security_script PROPERTIES TIMEOUT 60)

# The large-swarm scenarios are generated: the script must reproduce the shipped files.
add_test(NAME scenarios_generated
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scenarios_generated.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(scenarios_generated PROPERTIES TIMEOUT 60)
# The recording schema's sample types are the IDL's (scripts/recording_schema.py).
add_test(NAME recording_schema_idl
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/recording_schema.py --check-idl)
set_tests_properties(recording_schema_idl PROPERTIES TIMEOUT 60)

add_test(NAME cli_roundtrip
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_roundtrip.sh $<TARGET_FILE:apiary> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_roundtrip PROPERTIES TIMEOUT 120)

add_test(NAME scenario_schema
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scenario_schema.sh $<TARGET_FILE:apiary> ${PROJECT_SOURCE_DIR})
set_tests_properties(scenario_schema PROPERTIES TIMEOUT 120)

add_test(NAME plan_export
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plan_export.sh $<TARGET_FILE:apiary> ${PROJECT_SOURCE_DIR})
set_tests_properties(plan_export PROPERTIES TIMEOUT 120)

# Multi-process DDS integration tests: loopback only, one domain each, bounded in time.
add_executable(apiary-inject dds/inject_main.cpp)
target_link_libraries(apiary-inject PRIVATE apiary_dds apiary_yaml apiary_process CLI11::CLI11 apiary_warnings)
set(APIARY_SWARM_CASES demo workers kill restart missing inject request forge secure revision closedloop
    lost)
# Domains <= 100 keep the RTPS ports below Linux's ephemeral range (32768+), see docs/dds.md.
set(APIARY_SWARM_DOMAIN 61)
foreach(case IN LISTS APIARY_SWARM_CASES)
  add_test(NAME swarm_${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds/swarm_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                   ${case} ${APIARY_SWARM_DOMAIN})
  set_tests_properties(swarm_${case} PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
  math(EXPR APIARY_SWARM_DOMAIN "${APIARY_SWARM_DOMAIN} + 1")
endforeach()

# Matched terminal velocities through the farm and the agents (domain 74: 73 is netns').
add_test(NAME swarm_match
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds/swarm_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                 match 74)
set_tests_properties(swarm_match PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)

# The farm on several "hosts": network namespaces the test creates and removes itself (root
# only; exit 77 = skipped, with the reason printed). Needs iproute2 and fastdds-tools.
add_test(NAME swarm_netns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dds/netns_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 73)
set_tests_properties(swarm_netns PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# The core as a library: installed, then linked by a program outside the tree.
add_test(NAME install_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)

add_test(NAME reproduce_quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_quick.sh $<TARGET_FILE:apiary>)
set_tests_properties(reproduce_quick PROPERTIES TIMEOUT 300)

# libFuzzer targets (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DAPIARY_FUZZ=ON, or
# scripts/fuzz.sh (tests/fuzz/README.md).
option(APIARY_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(APIARY_FUZZ)
  add_subdirectory(fuzz)
endif()

# Cross-vendor: a Cyclone DDS 0.10 ground station (tests/interop/cyclone) drives and watches a
# Fast DDS swarm on loopback, domain 80 (both cases; RUN_SERIAL keeps them apart). Without
# Cyclone DDS they report SKIP (exit 77).
add_subdirectory(interop/cyclone)
add_test(NAME interop_cyclone
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/cyclone_test.sh ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR} 80 "${APIARY_CYCLONE_STATION}")
set_tests_properties(interop_cyclone PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# The same with DDS Security on every side (a deployment with signed submessages).
add_test(NAME interop_cyclone_secure
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/cyclone_test.sh ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR} 80 "${APIARY_CYCLONE_STATION}" secure)
set_tests_properties(interop_cyclone_secure PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Every binary's --help (and every apiary and apiary-station subcommand's): a description for
# every option, no source or build path, no {false} flags or 1.7e+09 defaults; a bad option is
# one line and exit 2. After interop/cyclone: APIARY_CYCLONE_STATION may be empty (skipped).
add_test(NAME help_texts
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/help_texts.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 $<TARGET_FILE:apiary> $<TARGET_FILE:apiary-planner> $<TARGET_FILE:apiary-agent>
                 $<TARGET_FILE:apiary-worker> $<TARGET_FILE:apiary-demo>
                 $<TARGET_FILE:apiary-station> $<TARGET_FILE:apiary-farm-bench>
                 $<TARGET_FILE:apiary-inject> "${APIARY_CYCLONE_STATION}")
set_tests_properties(help_texts PROPERTIES TIMEOUT 60)
# The ground station's recording and live view against a demo swarm (loopback, own domain).
# station_serve drives a headless Chromium (Debian's chromium) inside a fresh network
# namespace when it can make one.
add_test(NAME station_record
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/station/station_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} record 82)
set_tests_properties(station_record PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
add_test(NAME station_serve
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/station/station_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} serve 81)
set_tests_properties(station_serve PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
