# The numerical core: Eigen, SLEEF (vector sin/cos) and the standard library only
# (no DDS, no YAML, no I/O).
add_library(apiary_core
  src/certificate.cpp
  src/check.cpp
  src/log.cpp
  src/model.cpp
  src/flight.cpp
  src/scenario.cpp
  src/problem.cpp
  src/refine.cpp
  src/formation_problem.cpp
  src/benchmark_functions.cpp
  src/evaluator.cpp
  src/optimizer.cpp
  src/optimizer_registry.cpp
  src/abc.cpp
  src/pso.cpp
  src/ga.cpp
  src/hpsoga.cpp
  src/cmaes.cpp
  src/batch_kernel_sse2.cpp
  src/batch_kernel_avx2.cpp
  src/batch_kernel_avx512.cpp
)
# Each batch kernel is compiled for its own instruction set only; the library picks one
# at run time (FastestKernel), so the binary still runs on a CPU without AVX2/AVX-512.
set_source_files_properties(src/batch_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(src/batch_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mfma")
target_include_directories(apiary_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(apiary_core PRIVATE ${SLEEF_INCLUDE_DIR})
target_link_libraries(apiary_core PUBLIC Eigen3::Eigen Threads::Threads
                      PRIVATE ${SLEEF_LIBRARY} $<BUILD_INTERFACE:apiary_warnings>)
set_target_properties(apiary_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
add_library(Apiary::core ALIAS apiary_core)



