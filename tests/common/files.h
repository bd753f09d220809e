// Whole files for tests: read as bytes, written as text.
#ifndef MURAL_TESTS_COMMON_FILES_H_
#define MURAL_TESTS_COMMON_FILES_H_

#include <fstream>
#include <sstream>
#include <string>

namespace mural::testing {

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Singlepass (A.3), the spec and plan most cluster tests submit: read once per process.
inline const std::string& SinglepassSpec() {
  static const std::string* spec = new std::string(ReadFile("plans/experiments/singlepass.textpb"));
  return *spec;
}
inline const std::string& SinglepassPlan() {
  static const std::string* plan = new std::string(ReadFile("plans/library/singlepass.mpl"));
  return *plan;
}

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_FILES_H_
