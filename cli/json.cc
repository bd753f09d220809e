#include "cli/json.h"

#include <charconv>
#include <cmath>

#include "absl/strings/str_format.h"
#include "base/json_string.h"

namespace mural::cli {
namespace {

std::string Quote(const std::string& s) { return JsonString(s); }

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
