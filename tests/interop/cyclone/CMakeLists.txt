# The Cyclone DDS ground station of the cross-vendor test (ctest interop_cyclone): Cyclone
# DDS 0.10's C API, with the C types idlc generates from the same idl/apiary_msgs.idl as
# Apiary's Fast DDS code. Without Cyclone (Debian: cyclonedds-dev, cyclonedds-tools) the
# program is not built and the test reports SKIP (exit 77).
find_package(CycloneDDS 0.10 QUIET CONFIG)
if(NOT CycloneDDS_FOUND)
  message(STATUS "Cyclone DDS not found: interop_cyclone will be skipped")
  set(APIARY_CYCLONE_STATION "" PARENT_SCOPE)
  return()
endif()
enable_language(C)

# Final extensibility, as every Apiary type (XCDR1; docs/ground-station.md).
idlc_generate(TARGET apiary_cyclone_msgs FILES ${PROJECT_SOURCE_DIR}/idl/apiary_msgs.idl
              DEFAULT_EXTENSIBILITY final)

# Cyclone's DDS Security plugins: Debian installs them beside libddsc in a private directory.
find_library(APIARY_CYCLONE_SECURITY_AUTH dds_security_auth PATH_SUFFIXES libddsc0debian)
if(APIARY_CYCLONE_SECURITY_AUTH)
  get_filename_component(_apiary_cyclone_sec_dir ${APIARY_CYCLONE_SECURITY_AUTH} DIRECTORY)
else()
  set(_apiary_cyclone_sec_dir "")
endif()

add_executable(apiary-cyclone-station cyclone_station.cpp)
target_link_libraries(apiary-cyclone-station PRIVATE apiary_cyclone_msgs CycloneDDS::ddsc
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
# Apiary's warnings for the C++ only (the generated C types are compiled into this target).
target_compile_options(apiary-cyclone-station PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:$<TARGET_PROPERTY:apiary_warnings,INTERFACE_COMPILE_OPTIONS>>)
# The shared command-line parsing (header only: one-line errors, exit 2).
target_include_directories(apiary-cyclone-station
                           PRIVATE ${PROJECT_SOURCE_DIR}/common/process/include)
target_compile_definitions(apiary-cyclone-station
                           PRIVATE APIARY_CYCLONE_SECURITY_LIB_DIR="${_apiary_cyclone_sec_dir}")
set(APIARY_CYCLONE_STATION $<TARGET_FILE:apiary-cyclone-station> PARENT_SCOPE)
