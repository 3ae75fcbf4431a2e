# The wire and setup contract. Generated code gets no -Werror: it is protoc's, not ours.
# Outputs land in <build>/proto_gen/proto so code includes them as "proto/setup.pb.h".
set(SIMLOID_PROTOS setup.proto)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/protocol.proto)
  list(APPEND SIMLOID_PROTOS protocol.proto)
endif()
set(SIMLOID_PROTO_OUT ${CMAKE_BINARY_DIR}/proto_gen/proto)
file(MAKE_DIRECTORY ${SIMLOID_PROTO_OUT})
add_library(simloid_proto STATIC ${SIMLOID_PROTOS})
target_link_libraries(simloid_proto PUBLIC protobuf::libprotobuf)
target_include_directories(simloid_proto PUBLIC ${CMAKE_BINARY_DIR}/proto_gen ${SIMLOID_PROTO_OUT})
set_target_properties(simloid_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
protobuf_generate(TARGET simloid_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${SIMLOID_PROTO_OUT})
