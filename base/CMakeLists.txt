# The bottom layer every folder may use (DESIGN §2).
# -> mural_base: reading input files safely (read_file.h), error text that quotes caller
#    input safely (quote.h), retry backoff (backoff.h), SIGINT/SIGTERM as a stop flag
#    (stop_signal.h), an injectable clock (clock.h), the cores a cgroup CPU limit allows
#    (cpu_quota.h); status_macros.h is header-only.
mural_cc_library(NAME base
  SRCS read_file.cc quote.cc backoff.cc stop_signal.cc clock.cc cpu_quota.cc
  PUBLIC_DEPS absl::status absl::statusor absl::strings absl::time absl::synchronization
    absl::random_random absl::random_bit_gen_ref
)

# -> mural_json: the one JSON writer (json.h), on nlohmann-json (header-only). Only json.cc
#    includes json.hpp; the header needs json_fwd.hpp, hence the public dependency.
mural_cc_library(NAME json
  SRCS json.cc
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  DEPS absl::strings absl::str_format
)

# -> mural_flags: the command line of every binary (flags.h), on CLI11 (header-only).
mural_cc_library(NAME flags
  SRCS flags.cc
  PUBLIC_DEPS CLI11::CLI11
  DEPS mural::base absl::strings absl::str_format
)

# -> mural_log: the daemons' logs (log.h) on spdlog, the compiled shared library (the
#    header-only form would compile spdlog and fmt into every file that logs).
mural_cc_library(NAME log
  SRCS log.cc
  PUBLIC_DEPS spdlog::spdlog absl::strings
  DEPS mural::flags
)

# -> mural_grpc_tls: gRPC credentials from PEM files, and what counts as loopback.
mural_cc_library(NAME grpc_tls
  SRCS grpc_tls.cc
  PUBLIC_DEPS mural::base gRPC::grpc++ absl::statusor absl::strings absl::time
  DEPS OpenSSL::Crypto
)

# ThreadSanitizer builds only: Debian's Abseil mutexes made visible to TSan (see the file).
if(MURAL_TSAN)
  add_library(mural_tsan_mutex OBJECT tsan/absl_mutex_annotations.cc)
  target_include_directories(mural_tsan_mutex PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(mural_tsan_mutex PUBLIC absl::synchronization ${CMAKE_DL_LIBS})
endif()

# -> mural_metrics: a Prometheus registry and its text exposition format (metrics.h), and
#    the standard process metrics from /proc/self. Abseil only.
mural_cc_library(NAME metrics
  SRCS metrics.cc
  PUBLIC_DEPS absl::strings absl::synchronization
  DEPS mural::base
)

# -> mural_http: the daemons' HTTP(S) listener (http_server.h) on cpp-httplib, the compiled
#    library of Debian's libcpp-httplib-dev (built with OpenSSL).
mural_cc_library(NAME http
  SRCS http_server.cc
  PUBLIC_DEPS absl::status
  DEPS mural::base PkgConfig::CppHttplib absl::strings
)
