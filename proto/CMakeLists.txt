# The wire and setup contract. Generated code gets no -Werror: it is protoc's, not ours.
set(SIMLOID_PROTOS setup.proto)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/protocol.proto)
  list(APPEND SIMLOID_PROTOS protocol.proto)
endif()
add_library(simloid_proto STATIC ${SIMLOID_PROTOS})
target_link_libraries(simloid_proto PUBLIC protobuf::libprotobuf)
target_include_directories(simloid_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
set_target_properties(simloid_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
protobuf_generate(TARGET simloid_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} ${Protobuf_INCLUDE_DIRS}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/../proto_gen/proto)
target_include_directories(simloid_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/../proto_gen)
