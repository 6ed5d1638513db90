# Process plumbing shared by every binary: stop signals, child processes, the stderr log sink.
add_library(apiary_process src/child_process.cpp src/log_sink.cpp)
target_include_directories(apiary_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(apiary_process PUBLIC apiary_core PRIVATE apiary_warnings)
