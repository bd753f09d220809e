// The project's one JSON writer: the `--json` output of `mural` and report.json. A document
// is built from values; object members keep the order they were added in, so the same
// document is the same bytes on every run (protobuf's Struct prints its hash order). The
// values are nlohmann-json's ordered documents; the text is ours (JsonStyle): doubles are
// formatted as the caller asks, never in nlohmann's own way.
//
//   Json o = Json::Object();
//   o.Add("ok", Json::Bool(true)).Add("n", Json::Int(3)).Add("x", Json::Number(0.5));
//   o.Dump();                       // {"ok":true,"n":3,"x":0.5}
//   o.Dump(JsonStyle::Report());    // {"ok": true, "n": 3, "x": 0.500000}
//   Json::Object().Add("o", o).Dump(JsonStyle::Report());
//                                   // {\n  "o": {"ok": true, "n": 3, "x": 0.500000}\n}
//
// Strings are escaped as RFC 8259 §7 requires: quotes, backslashes and every control byte
// (\n, else \u00XX); other bytes pass through unchanged, so UTF-8 stays as it is.
// A Json is a value (copies are deep); not safe for concurrent mutation.
#ifndef MURAL_BASE_JSON_H_
#define MURAL_BASE_JSON_H_

#include <cstdint>
#include <memory>
#include <string>

#include "nlohmann/json_fwd.hpp"

namespace mural {

// How Json::Dump lays a document out.
struct JsonStyle {
  std::string comma = ",";  // between the members of a container kept on one line
  std::string colon = ":";  // between a key and its value
  // Containers less deep than this (the document is depth 0) put each member on a line of
  // its own, indented by two spaces a level; one whose members are all scalars stays on one
  // line. An empty one on lines is an empty line between its brackets. 0: one line.
  int line_depth = 0;
  // Doubles with this many decimals (printf's %.Nf); negative: the shortest text that reads
  // back as the same double (std::to_chars). NaN and infinities are null either way.
  int decimals = -1;

  // {"a":1,"b":[0.25,"x"]}: the command line's --json.
  static JsonStyle Compact() { return {}; }
  // report.json: members of the document and of its containers on lines, ", " and ": ",
  // doubles with six decimals.
  static JsonStyle Report() { return {", ", ": ", 2, 6}; }
};

class Json {
 public:
  static Json Object();
  static Json Array();
  static Json String(std::string s);
  static Json Number(double v);
  static Json Int(int64_t v);
  static Json Bool(bool b);

  Json(const Json& other);
  Json(Json&& other) noexcept;
  Json& operator=(const Json& other);
  Json& operator=(Json&& other) noexcept;
  ~Json();

  // An object's member (a key added again replaces its value, in its first place).
  Json& Add(std::string key, Json value);
  // An array's next element.
  Json& Push(Json value);

  std::string Dump(const JsonStyle& style = JsonStyle::Compact()) const;

 private:
  explicit Json(nlohmann::ordered_json value);
  // Behind a pointer so that json.hpp (seconds of compile time) stays out of every includer;
  // null only in a moved-from Json, which may be assigned or destroyed, nothing else.
  std::unique_ptr<nlohmann::ordered_json> value_;
};

}  // namespace mural

#endif  // MURAL_BASE_JSON_H_
