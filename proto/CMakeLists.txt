# Wire types (mural/v1/*.proto) -> mural_proto. Generated code is compiled without
# the project's -Werror: it is protoc's, not ours.
set(MURAL_PROTOS mural/v1/plan.proto mural/v1/experiment.proto mural/v1/cluster.proto)

set(generated_srcs)
foreach(proto ${MURAL_PROTOS})
  get_filename_component(stem ${proto} NAME_WE)
  get_filename_component(dir ${proto} DIRECTORY)
  set(out_cc ${CMAKE_CURRENT_BINARY_DIR}/${dir}/${stem}.pb.cc)
  set(out_h ${CMAKE_CURRENT_BINARY_DIR}/${dir}/${stem}.pb.h)
  add_custom_command(
    OUTPUT ${out_cc} ${out_h}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${CMAKE_CURRENT_BINARY_DIR}
      ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto} protobuf::protoc
    COMMENT "protoc ${proto}")
  list(APPEND generated_srcs ${out_cc})
endforeach()

add_library(mural_proto STATIC ${generated_srcs})
add_library(mural::proto ALIAS mural_proto)
# Includes as "proto/mural/v1/plan.pb.h" would tie users to the build tree layout;
# generated headers are included as "mural/v1/plan.pb.h".
target_include_directories(mural_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mural_proto PUBLIC protobuf::libprotobuf)

# gRPC services of cluster.proto -> mural_proto_grpc (stubs and service bases).
set(grpc_cc ${CMAKE_CURRENT_BINARY_DIR}/mural/v1/cluster.grpc.pb.cc)
set(grpc_h ${CMAKE_CURRENT_BINARY_DIR}/mural/v1/cluster.grpc.pb.h)
add_custom_command(
  OUTPUT ${grpc_cc} ${grpc_h}
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --grpc_out=${CMAKE_CURRENT_BINARY_DIR}
    --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
    ${CMAKE_CURRENT_SOURCE_DIR}/mural/v1/cluster.proto
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mural/v1/cluster.proto protobuf::protoc
  COMMENT "grpc_cpp_plugin mural/v1/cluster.proto")
add_library(mural_proto_grpc STATIC ${grpc_cc})
add_library(mural::proto_grpc ALIAS mural_proto_grpc)
target_link_libraries(mural_proto_grpc PUBLIC mural_proto gRPC::grpc++)
