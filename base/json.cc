#include "base/json.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <utility>

#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "nlohmann/json.hpp"

namespace mural {
namespace {

using Value = nlohmann::ordered_json;

// Our own escaping, not nlohmann's: its \t, \r, \b and \f would change the bytes of
// outputs that have always said \u0009..., and it throws on bytes that are not UTF-8.
void AppendString(absl::string_view s, std::string* out) {
  *out += '"';
  for (char c : s) {
    switch (c) {
      case '"':
        *out += "\\\"";
        break;
      case '\\':
        *out += "\\\\";
        break;
      case '\n':
        *out += "\\n";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          *out += absl::StrFormat("\\u%04x", static_cast<unsigned char>(c));
        } else {
          *out += c;
        }
    }
  }
  *out += '"';
}

void AppendDouble(double v, const JsonStyle& style, std::string* out) {
  if (!std::isfinite(v)) {
    *out += "null";
  } else if (style.decimals >= 0) {
    *out += absl::StrFormat("%.*f", style.decimals, v);
  } else {
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    out->append(buf, end);
  }
}

void Append(const Value& v, const JsonStyle& style, int depth, std::string* out);

// On lines: "{\n" + one indented member a line, joined by ",\n" + "\n" + indent + "}".
void AppendContainer(const Value& v, const JsonStyle& style, int depth, std::string* out) {
  const bool object = v.is_object();
  bool lines = depth < style.line_depth;
  if (lines && !v.empty()) {
    lines = !std::all_of(v.begin(), v.end(), [](const Value& m) { return m.is_primitive(); });
  }
  const std::string indent(lines ? 2 * (depth + 1) : 0, ' ');
  *out += object ? '{' : '[';
  if (lines) *out += '\n';
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (it != v.begin()) *out += lines ? ",\n" : style.comma;
    *out += indent;
    if (object) {
      AppendString(it.key(), out);
      *out += style.colon;
    }
    Append(*it, style, depth + 1, out);
  }
  if (lines) *out += "\n" + std::string(2 * depth, ' ');
  *out += object ? '}' : ']';
}

void Append(const Value& v, const JsonStyle& style, int depth, std::string* out) {
  if (v.is_structured()) {
    AppendContainer(v, style, depth, out);
  } else if (v.is_string()) {
    AppendString(v.get_ref<const std::string&>(), out);
  } else if (v.is_number_float()) {
    AppendDouble(v.get<double>(), style, out);
  } else {
    *out += v.dump();  // null, a boolean or an integer: one spelling each
  }
}

}  // namespace

Json::Json(Value value) : value_(std::make_unique<Value>(std::move(value))) {}
Json::Json(const Json& other) : value_(std::make_unique<Value>(*other.value_)) {}
Json::Json(Json&& other) noexcept = default;
Json& Json::operator=(const Json& other) {
  if (this != &other) value_ = std::make_unique<Value>(*other.value_);
  return *this;
}
Json& Json::operator=(Json&& other) noexcept = default;
Json::~Json() = default;

Json Json::Object() { return Json(Value::object()); }
Json Json::Array() { return Json(Value::array()); }
Json Json::String(std::string s) { return Json(Value(std::move(s))); }
Json Json::Number(double v) { return Json(Value(v)); }
Json Json::Int(int64_t v) { return Json(Value(v)); }
Json Json::Bool(bool b) { return Json(Value(b)); }

Json& Json::Add(std::string key, Json value) {
  assert(value_->is_object());
  (*value_)[std::move(key)] = std::move(*value.value_);
  return *this;
}

Json& Json::Push(Json value) {
  assert(value_->is_array());
  value_->push_back(std::move(*value.value_));
  return *this;
}

std::string Json::Dump(const JsonStyle& style) const {
  std::string out;
  Append(*value_, style, 0, &out);
  return out;
}

}  // namespace mural
