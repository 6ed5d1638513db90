# DDS adapters: participant/QoS handling, IDL <-> core conversion, the worker farm.
set(APIARY_IDL ${PROJECT_SOURCE_DIR}/idl/apiary_msgs.idl)
set(GEN_DIR ${CMAKE_BINARY_DIR}/generated)
set(GEN_SRCS ${GEN_DIR}/apiary_msgs.cxx ${GEN_DIR}/apiary_msgsPubSubTypes.cxx)
file(MAKE_DIRECTORY ${GEN_DIR})
add_custom_command(
  OUTPUT ${GEN_SRCS} ${GEN_DIR}/apiary_msgs.h ${GEN_DIR}/apiary_msgsPubSubTypes.h
  COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR} ${APIARY_IDL}
  DEPENDS ${APIARY_IDL}
  COMMENT "fastddsgen: generating the DDS types from idl/apiary_msgs.idl"
  VERBATIM)

# The generated code is not ours to keep warning-free under -Wconversion.
add_library(apiary_msgs STATIC ${GEN_SRCS})
target_include_directories(apiary_msgs PUBLIC ${GEN_DIR})
target_link_libraries(apiary_msgs PUBLIC fastrtps fastcdr)
set_target_properties(apiary_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(apiary_dds src/node.cpp src/convert.cpp src/farm_evaluator.cpp)
target_include_directories(apiary_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(apiary_dds PUBLIC apiary_core apiary_msgs fastrtps fastcdr PRIVATE apiary_warnings)
target_compile_definitions(apiary_dds PRIVATE APIARY_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
