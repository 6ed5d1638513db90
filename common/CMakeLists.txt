# The numerical core: Eigen and the standard library only (no DDS, no YAML, no I/O).
add_library(apiary_core
  src/model.cpp
  src/scenario.cpp
  src/problem.cpp
  src/formation_problem.cpp
  src/benchmark_functions.cpp
  src/evaluator.cpp
  src/optimizer.cpp
  src/abc.cpp
  src/pso.cpp
  src/ga.cpp
  src/hpsoga.cpp
)
target_include_directories(apiary_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(apiary_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE apiary_warnings)

add_subdirectory(config)
add_subdirectory(dds)
