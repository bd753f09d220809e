#include "cli/json.h"

#include <charconv>
#include <cmath>

#include "absl/strings/str_format.h"

namespace mural::cli {
namespace {

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += absl::StrFormat("\\u%04x", static_cast<unsigned char>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace

Json Json::Number(double v) {
  Json j(Kind::kRaw);
  if (!std::isfinite(v)) {
    j.text_ = "null";
    return j;
  }
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  j.text_.assign(buf, end);
  return j;
}

std::string Json::Dump() const {
  switch (kind_) {
    case Kind::kString:
      return Quote(text_);
    case Kind::kRaw:
      return text_;
    case Kind::kObject:
    case Kind::kArray: {
      const bool object = kind_ == Kind::kObject;
      std::string out = object ? "{" : "[";
      for (size_t i = 0; i < members_.size(); ++i) {
        if (i > 0) out += ",";
        if (object) out += Quote(members_[i].first) + ":";
        out += members_[i].second.Dump();
      }
      return out + (object ? "}" : "]");
    }
  }
  return "null";
}

}  // namespace mural::cli
