cmake_minimum_required(VERSION 3.25)
project(mural_cluster VERSION 0.1.0 LANGUAGES CXX)

# One build for every component of docs/architecture.md. Each folder is a subdirectory
# with its own library target, aliased as mural::<name>.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MURAL_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(MURAL_BENCH "Build the Google Benchmark targets" ON)
option(MURAL_TESTS "Build the tests (off: the binaries only, as the container image does)" ON)
option(MURAL_TSAN "Link base/tsan's Abseil mutex annotations into every executable (preset tsan)" OFF)

# With ccache installed, recompiling a file that did not change is a copy from the cache.
# base_dir hashes paths relative to the source tree, so two clones of one commit (a
# developer's and CI's) share entries; the debug info then names the tree that compiled first.
option(MURAL_CCACHE "Compile through ccache when it is installed" ON)
find_program(MURAL_CCACHE_PROGRAM ccache)
if(MURAL_CCACHE AND MURAL_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
      ${MURAL_CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(MuralHelpers)

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)
if(MURAL_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
find_package(SQLite3 REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
# Boost.Math (Student's t in experiment/statistics.cc) is header-only: Boost::headers.
find_package(Boost 1.74 CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
# cpp-httplib (the daemons' HTTP listener, base/http_server.cc): Debian ships a compiled
# library with a pkg-config file (its flags turn on OpenSSL, zlib and brotli support).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CppHttplib REQUIRED IMPORTED_TARGET cpp-httplib)
if(MURAL_BENCH)
  find_package(benchmark CONFIG REQUIRED)
endif()
# The coordinator allocates and frees a message per trial from many RPC threads at once;
# gperftools' tcmalloc does that with about a third less CPU than glibc's malloc
# (bench/coordinator). Off under a sanitizer, which brings its own allocator.
option(MURAL_TCMALLOC "Link mural-coordinator with gperftools' tcmalloc_minimal" ON)
if(MURAL_TCMALLOC)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TCMALLOC REQUIRED IMPORTED_TARGET libtcmalloc_minimal)
endif()

enable_testing()

add_subdirectory(base)
add_subdirectory(proto)
add_subdirectory(plans)
add_subdirectory(sim)
add_subdirectory(agent)
add_subdirectory(arena)
add_subdirectory(experiment)
add_subdirectory(worker)
add_subdirectory(coordinator)
add_subdirectory(cli)
if(MURAL_TESTS)
  add_subdirectory(tests)
endif()
if(MURAL_BENCH)
  add_subdirectory(bench)
endif()
