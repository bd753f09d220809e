#include "sim/protocol/sexpr.h"

#include <charconv>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace mural::protocol {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

class Reader {
 public:
  explicit Reader(absl::string_view text) : text_(text) {}

  absl::StatusOr<SExpr> ReadAll() {
    SExpr e;
    if (!Read(&e, 0)) return absl::InvalidArgumentError(error_);
    while (pos_ < text_.size() && (IsSpace(text_[pos_]) || text_[pos_] == '\0')) ++pos_;
    if (pos_ != text_.size()) {
      return absl::InvalidArgumentError(absl::StrCat("unexpected text after position ", pos_));
    }
    return e;
  }

 private:
  bool Fail(std::string message) {
    error_ = std::move(message);
    return false;
  }

  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) ++pos_;
  }

  bool Read(SExpr* out, int depth) {
    SkipSpace();
    if (pos_ >= text_.size()) return Fail("unexpected end of message");
    const char c = text_[pos_];
    if (c == '(') {
      if (depth >= kMaxDepth) return Fail("message nested too deeply");
      ++pos_;
      out->kind = SExpr::Kind::kList;
      while (true) {
        SkipSpace();
        if (pos_ >= text_.size()) return Fail("missing ')'");
        if (text_[pos_] == ')') {
          ++pos_;
          return true;
        }
        SExpr& child = out->list.emplace_back();
        if (!Read(&child, depth + 1)) return false;
      }
    }
    if (c == ')') return Fail(absl::StrCat("unexpected ')' at position ", pos_));
    if (c == '"') {
      const size_t end = text_.find('"', pos_ + 1);
      if (end == absl::string_view::npos) return Fail("unterminated string");
      out->kind = SExpr::Kind::kString;
      out->atom = std::string(text_.substr(pos_ + 1, end - pos_ - 1));
      pos_ = end + 1;
      return true;
    }
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_]) && text_[pos_] != '(' &&
           text_[pos_] != ')' && text_[pos_] != '"' && text_[pos_] != '\0') {
      const unsigned char u = static_cast<unsigned char>(text_[pos_]);
      if (u < 0x20 || u >= 0x7f) return Fail("non-printable byte in message");
      ++pos_;
    }
    out->kind = SExpr::Kind::kAtom;
    out->atom = std::string(text_.substr(start, pos_ - start));
    if (out->atom.empty()) return Fail("empty token");
    return true;
  }

  absl::string_view text_;
  size_t pos_ = 0;
  std::string error_;
};

}  // namespace

std::optional<double> SExpr::AsNumber() const {
  if (kind != Kind::kAtom || atom.empty()) return std::nullopt;
  const char* first = atom.data();
  const char* last = first + atom.size();
  if (*first == '+') ++first;
  double v = 0;
  auto [end, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || end != last || !std::isfinite(v)) return std::nullopt;
  return v;
}

absl::string_view SExpr::Head() const {
  if (kind != Kind::kList || list.empty() || !list[0].is_atom()) return "";
  return list[0].atom;
}

absl::StatusOr<SExpr> ParseSExpr(absl::string_view text) {
  if (text.size() > kMaxBytes) return absl::InvalidArgumentError("message too long");
  return Reader(text).ReadAll();
}

}  // namespace mural::protocol
