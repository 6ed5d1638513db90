# apiary-agent: one simulated UAV. flight.* has no DDS and is unit-tested.
add_library(apiary_flight flight.cpp)
target_include_directories(apiary_flight PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(apiary_flight PUBLIC apiary_core PRIVATE apiary_warnings)

add_executable(apiary-agent agent_main.cpp)
target_link_libraries(apiary-agent PRIVATE apiary_flight apiary_dds apiary_config CLI11::CLI11 apiary_warnings)
