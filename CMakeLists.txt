cmake_minimum_required(VERSION 3.22)
project(apiary VERSION 0.1.0 LANGUAGES CXX)

# Apiary: UAV formation reconfiguration planning (Yang et al., Drones 2023).
# Layers (docs/architecture.md): common/core (numerical core, Eigen + std only)
#   <- common/yaml, common/dds, common/process <- planner/ (one folder per binary), agent/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(APIARY_BUILD_TESTS "Build the GoogleTest suites" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
# SLEEF: vectorised sincos for the batch kernels (Debian's libsleef-dev ships no CMake config).
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(SLEEF_LIBRARY sleef REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

add_library(apiary_warnings INTERFACE)
target_compile_options(apiary_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)

include(GNUInstallDirs)
add_subdirectory(common)
add_subdirectory(planner)
add_subdirectory(agent)

# `cmake --install`: the numerical core and its YAML loader as a CMake package, so that
# another program can `find_package(Apiary)` and link Apiary::core / Apiary::yaml
# (docs/library.md); the scenarios and presets go to share/apiary/config.
include(CMakePackageConfigHelpers)
install(TARGETS apiary_core apiary_yaml EXPORT ApiaryTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY common/core/include/apiary common/yaml/include/apiary
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY config/scenarios config/optimizers DESTINATION ${CMAKE_INSTALL_DATADIR}/apiary/config)
install(EXPORT ApiaryTargets NAMESPACE Apiary:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Apiary)
configure_package_config_file(cmake/ApiaryConfig.cmake.in ${CMAKE_BINARY_DIR}/ApiaryConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Apiary
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ApiaryConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ApiaryConfig.cmake ${CMAKE_BINARY_DIR}/ApiaryConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Apiary)

if(APIARY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
