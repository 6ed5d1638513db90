# apiary-agent: one simulated UAV. flight.* (no DDS) and the Agent role are libraries,
# unit-tested without starting processes; main.cpp is wiring only.
add_library(apiary_flight flight.cpp)
target_include_directories(apiary_flight PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(apiary_flight PUBLIC apiary_core PRIVATE apiary_warnings)

add_library(apiary_agent_role agent.cpp)
target_include_directories(apiary_agent_role PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(apiary_agent_role PUBLIC apiary_flight apiary_dds PRIVATE apiary_warnings)

add_executable(apiary-agent main.cpp)
target_link_libraries(apiary-agent PRIVATE apiary_agent_role apiary_yaml apiary_process CLI11::CLI11 apiary_warnings)
