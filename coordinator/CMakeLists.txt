# The coordinator (DESIGN §4.6). Never links the simulator or the agents.
# -> mural_coordinator: the lease state machine, the SQLite store, jobs and their driver.
mural_cc_library(NAME coordinator
  SRCS lease_table.cc store.cc coordinator.cc remote_executor.cc metrics.cc auth.cc
  PUBLIC_DEPS mural::base mural::metrics mural::experiment mural::proto SQLite::SQLite3 absl::status absl::statusor
    absl::strings absl::time absl::synchronization
  DEPS mural::log
)

mural_cc_library(NAME coordinator_service
  SRCS service.cc rpc_metrics.cc
  PUBLIC_DEPS mural::coordinator mural::proto_grpc
  DEPS mural::log
)

# The daemon.
mural_cc_binary(NAME mural-coordinator SRCS main.cc
  DEPS mural::coordinator_service mural::coordinator_web mural::base mural::flags mural::log
    mural::grpc_tls mural::http
    gRPC::grpc++_reflection)
if(MURAL_TCMALLOC)
  # --no-as-needed: nothing calls tcmalloc by name; it replaces malloc by being loaded.
  target_link_libraries(mural-coordinator PRIVATE -Wl,--no-as-needed PkgConfig::TCMALLOC -Wl,--as-needed)
endif()

# The dashboard and its JSON API on the HTTP listener (dashboard.h); its page, script and
# style are the files of web/, built into the binary as string constants (web_assets.h).
set(web_files index.html login.html dashboard.js dashboard.css)
set(web_constants kIndexHtml kLoginHtml kDashboardJs kDashboardCss)
set(web_entries)
set(web_paths)
foreach(file constant IN ZIP_LISTS web_files web_constants)
  list(APPEND web_entries "${constant}=${CMAKE_CURRENT_SOURCE_DIR}/web/${file}")
  list(APPEND web_paths ${CMAKE_CURRENT_SOURCE_DIR}/web/${file})
endforeach()
string(REPLACE ";" "|" web_entries_arg "${web_entries}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
    -DNAMESPACE=mural::coordinator::web -DHEADER=coordinator/web_assets.h
    "-DFILES=${web_entries_arg}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${web_paths} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "embedding coordinator/web/ in web_assets.cc"
  VERBATIM)
mural_cc_library(NAME coordinator_web
  SRCS dashboard.cc ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  PUBLIC_DEPS mural::coordinator mural::http
  DEPS mural::log absl::strings
)
