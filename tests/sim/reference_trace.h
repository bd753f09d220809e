// The reference trace recorded from the real Soccer Server, for the simulator's tests.
// Tests run from the source directory; the recording is kept in tests/sim/testdata.
#ifndef MURAL_TESTS_SIM_REFERENCE_TRACE_H_
#define MURAL_TESTS_SIM_REFERENCE_TRACE_H_

#include <fstream>
#include <sstream>
#include <string>

#include "gtest/gtest.h"

namespace mural::testing {

inline constexpr char kReferenceTracePath[] = "tests/sim/testdata/traces-v15-noise-off.txt";

// The whole trace, or a failure naming where the file was looked for.
inline ::testing::AssertionResult ReadReferenceTrace(std::string* text) {
  std::ifstream in(kReferenceTracePath);
  if (!in) {
    return ::testing::AssertionFailure()
           << "reference trace not found at " << kReferenceTracePath
           << " (relative to the working directory; tests run from the source directory)";
  }
  std::stringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return ::testing::AssertionSuccess();
}

}  // namespace mural::testing

#endif  // MURAL_TESTS_SIM_REFERENCE_TRACE_H_
