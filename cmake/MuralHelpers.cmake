# Small helpers so that every component declares its targets the same way.
#
#   mural_cc_library(NAME plans SRCS a.cc b.cc DEPS absl::status [PUBLIC_DEPS ...])
#     -> static library mural_plans, alias mural::plans, project warnings as errors.
#   mural_cc_binary(NAME mural SRCS main.cc DEPS mural::plans)
#   mural_cc_test(NAME plans_parser_test SRCS parser_test.cc DEPS mural::plans LABELS unit)
#     -> gtest executable registered with ctest, one ctest entry per test case, with every
#        label given (LABELS system concurrency: both).

set(MURAL_WARNINGS -Wall -Wextra -Werror)
# GCC 12 reports false positives at -O3 inside libstdc++: -Wrestrict in std::string (GCC bug
# 105329) and -Wmaybe-uninitialized in std::variant's storage (bug 105593). Not ours to fix.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND MURAL_WARNINGS -Wno-restrict -Wno-maybe-uninitialized)
endif()

function(mural_apply_warnings target)
  target_compile_options(${target} PRIVATE ${MURAL_WARNINGS})
endfunction()

# Executables of a ThreadSanitizer build carry base/tsan's mutex annotations.
function(mural_link_tsan target)
  if(MURAL_TSAN)
    target_link_libraries(${target} PRIVATE mural_tsan_mutex)
  endif()
endfunction()

function(mural_cc_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;PUBLIC_DEPS" ${ARGN})
  add_library(mural_${ARG_NAME} STATIC ${ARG_SRCS})
  add_library(mural::${ARG_NAME} ALIAS mural_${ARG_NAME})
  target_include_directories(mural_${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(mural_${ARG_NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_DEPS})
  mural_apply_warnings(mural_${ARG_NAME})
endfunction()

function(mural_cc_binary)
  cmake_parse_arguments(ARG "" "NAME;OUTPUT_NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  mural_link_tsan(${ARG_NAME})
  if(ARG_OUTPUT_NAME)
    set_target_properties(${ARG_NAME} PROPERTIES OUTPUT_NAME ${ARG_OUTPUT_NAME})
  endif()
  mural_apply_warnings(${ARG_NAME})
endfunction()

include(GoogleTest)
# SERIAL: the suite's tests run alone (RUN_SERIAL), for those whose subject is timing that
# other tests' load would change (a real-time server's clock, players joining within a
# synch server's 50 ms pause).
function(mural_cc_test)
  cmake_parse_arguments(ARG "SERIAL" "NAME" "SRCS;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gmock GTest::gtest_main)
  mural_link_tsan(${ARG_NAME})
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})  # tests/common/...
  mural_apply_warnings(${ARG_NAME})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${ARG_NAME}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60)
  # Labels set here, after discovery, from the list it makes: a list of labels does not
  # survive gtest_discover_tests' PROPERTIES.
  set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_labels.cmake")
  # TEST_TMPDIR (gtest's TempDir()): one directory per build tree, so the release, asan and
  # tsan builds, or two clones, never share a test's files.
  file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/test-tmp")
  set(serial "")
  if(ARG_SERIAL)
    set(serial " RUN_SERIAL TRUE")
  endif()
  file(WRITE "${labels_file}"
    "if(${ARG_NAME}_TESTS)\n"
    "  set_tests_properties(\${${ARG_NAME}_TESTS} PROPERTIES LABELS \"${ARG_LABELS}\"\n"
    "    ENVIRONMENT \"TEST_TMPDIR=${CMAKE_BINARY_DIR}/test-tmp\"${serial})\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
  # The sanitizer builds build what the concurrency tests need (tests/CMakeLists.txt).
  if("concurrency" IN_LIST ARG_LABELS)
    set_property(GLOBAL APPEND PROPERTY MURAL_CONCURRENCY_TESTS ${ARG_NAME})
  endif()
endfunction()
