include(GoogleTest)
add_executable(core_tests
  test_dynamics.cpp
  test_objective.cpp
  test_optimizers.cpp
  test_config.cpp
  test_cli_json.cpp
)
target_link_libraries(core_tests PRIVATE apiary_app GTest::gtest_main apiary_warnings)
target_compile_definitions(core_tests PRIVATE APIARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_test(NAME cli_roundtrip
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_roundtrip.sh $<TARGET_FILE:apiary> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_roundtrip PROPERTIES TIMEOUT 120)
