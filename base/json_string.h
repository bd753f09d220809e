// A JSON string literal (RFC 8259 §7): quotes and backslashes escaped, every control byte
// too (\n, else \u00XX); other bytes pass through, so UTF-8 stays as it is. The one escaper
// of the project's JSON writers (cli/json.h for --json, experiment/report.cc for
// report.json): a spec name holding a newline once made report.json invalid.
//
//   JsonString("a\"b\n")  ->  "\"a\\\"b\\n\""
#ifndef MURAL_BASE_JSON_STRING_H_
#define MURAL_BASE_JSON_STRING_H_

#include <string>

#include "absl/strings/string_view.h"

namespace mural {

std::string JsonString(absl::string_view s);

}  // namespace mural

#endif  // MURAL_BASE_JSON_STRING_H_
