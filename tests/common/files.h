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

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_FILES_H_
