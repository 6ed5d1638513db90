cmake_minimum_required(VERSION 3.16)
project(ds_repro CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
# Apiary's own QoS file and IDL (this folder is tests/dds/datasharing-repro of the repository).
set(APIARY_ROOT ${PROJECT_SOURCE_DIR}/../../..)
add_compile_definitions(REPRO_QOS_FILE="${APIARY_ROOT}/config/dds/apiary_qos.xml")

# Same pattern as common/dds/CMakeLists.txt: fastddsgen into the build tree,
# -replace, the -d folder made first, one JVM run for both IDL files.
set(GEN_DIR ${CMAKE_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${GEN_DIR})
set(IDLS ${PROJECT_SOURCE_DIR}/idl/ds_repro.idl ${APIARY_ROOT}/idl/apiary_msgs.idl)
set(GEN_SRCS ${GEN_DIR}/ds_repro.cxx ${GEN_DIR}/ds_reproPubSubTypes.cxx
             ${GEN_DIR}/apiary_msgs.cxx ${GEN_DIR}/apiary_msgsPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${GEN_SRCS}
  COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR} ${IDLS}
  DEPENDS ${IDLS}
  COMMENT "fastddsgen on idl/ds_repro.idl and idl/apiary_msgs.idl"
  VERBATIM)
add_library(repro_msgs STATIC ${GEN_DIR}/ds_repro.cxx ${GEN_DIR}/ds_reproPubSubTypes.cxx)
target_include_directories(repro_msgs PUBLIC ${GEN_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(repro_msgs PUBLIC fastrtps fastcdr)
add_library(full_msgs STATIC ${GEN_DIR}/apiary_msgs.cxx ${GEN_DIR}/apiary_msgsPubSubTypes.cxx)
target_include_directories(full_msgs PUBLIC ${GEN_DIR})
target_link_libraries(full_msgs PUBLIC fastrtps fastcdr)

add_executable(uav_pub src/uav_pub.cpp)
target_link_libraries(uav_pub repro_msgs)
add_executable(state_sub src/state_sub.cpp)
target_link_libraries(state_sub repro_msgs)
add_executable(type_probe src/type_probe.cpp)
add_executable(type_probe_full src/type_probe.cpp)
target_compile_definitions(type_probe_full PRIVATE FULL)
target_link_libraries(type_probe_full full_msgs)
target_include_directories(type_probe_full PRIVATE src)
target_link_libraries(type_probe repro_msgs)
add_executable(pingpong src/pingpong.cpp)
target_link_libraries(pingpong repro_msgs)
