# The "who uses whom" table of docs/architecture.md, kept by the code (scripts/check-layering).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The real tree keeps to the table.
add_test(NAME layering
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-layering ${PROJECT_SOURCE_DIR})

# The checker finds the one include and the one link violation of the fixture tree.
add_test(NAME layering_fixture
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/expect_violations.py
    ${PROJECT_SOURCE_DIR}/scripts/check-layering ${CMAKE_CURRENT_SOURCE_DIR}/fixture)

set_tests_properties(layering layering_fixture PROPERTIES LABELS unit)
