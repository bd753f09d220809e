#include "plans/internal/lexer.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>

#include "absl/strings/str_format.h"

namespace mural::plans::internal {
namespace {

// Character classes in one table: the lexer looks at every byte, so one load per byte
// instead of a chain of comparisons (the lexer is most of the parse time).
enum : uint8_t { kSpace = 1, kDelimiter = 2, kSymbolStart = 4, kSymbolChar = 8, kDigit = 16 };

constexpr std::array<uint8_t, 256> MakeClasses() {
  std::array<uint8_t, 256> t{};
  for (char c : {' ', '\t', '\r', '\f', '\v'}) t[static_cast<uint8_t>(c)] = kSpace | kDelimiter;
  t[static_cast<uint8_t>('\n')] = kDelimiter;
  for (char c : {'(', ')', ';'}) t[static_cast<uint8_t>(c)] = kDelimiter;
  for (int c = 'A'; c <= 'Z'; ++c) t[c] = kSymbolStart | kSymbolChar;
  for (int c = 'a'; c <= 'z'; ++c) t[c] = kSymbolStart | kSymbolChar;
  t[static_cast<uint8_t>('_')] = kSymbolStart | kSymbolChar;
  for (int c = '0'; c <= '9'; ++c) t[c] = kDigit | kSymbolChar;
  t[static_cast<uint8_t>('-')] = kSymbolChar;
  t[static_cast<uint8_t>('.')] = kSymbolChar;
  return t;
}
constexpr std::array<uint8_t, 256> kClasses = MakeClasses();

uint8_t ClassOf(char c) { return kClasses[static_cast<uint8_t>(c)]; }
bool IsDelimiter(char c) { return ClassOf(c) & kDelimiter; }
bool IsDigit(char c) { return ClassOf(c) & kDigit; }
bool IsSymbolStart(char c) { return ClassOf(c) & kSymbolStart; }
bool IsSymbolChar(char c) { return ClassOf(c) & kSymbolChar; }

std::string Describe(char c) {
  unsigned char u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u < 0x7f) return absl::StrFormat("'%c'", c);
  return absl::StrFormat("byte 0x%02x", u);
}

}  // namespace

Token Lexer::Error(SourceLocation loc, std::string message) {
  error_ = std::move(message);
  Token t;
  t.kind = Token::Kind::kError;
  t.loc = loc;
  return t;
}

Token Lexer::Next() {
  // Skip whitespace and comments.
  while (pos_ < src_.size()) {
    char c = src_[pos_];
    if (c == '\n') {
      ++pos_;
      ++line_;
      line_start_ = pos_;
    } else if (ClassOf(c) & kSpace) {
      ++pos_;
    } else if (c == ';') {
      while (pos_ < src_.size() && src_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
  Token t;
  t.loc = Here();
  if (pos_ >= src_.size()) {
    t.kind = Token::Kind::kEnd;
    return t;
  }
  char c = src_[pos_];
  if (c == '(' || c == ')') {
    t.kind = c == '(' ? Token::Kind::kOpen : Token::Kind::kClose;
    t.text = src_.substr(pos_, 1);
    ++pos_;
    return t;
  }
  size_t start = pos_;
  while (pos_ < src_.size() && !IsDelimiter(src_[pos_])) ++pos_;
  t.text = src_.substr(start, pos_ - start);
  if (t.text.size() > kMaxTokenLength) {
    return Error(t.loc, absl::StrFormat("token longer than %d bytes", kMaxTokenLength));
  }
  if (IsDigit(c) || ((c == '-' || c == '.') && t.text.size() > 1)) {
    const char* first = t.text.data();
    const char* last = first + t.text.size();
    auto [end, ec] = std::from_chars(first, last, t.number);
    if (ec == std::errc::result_out_of_range) {
      return Error(t.loc, absl::StrFormat("number '%s' is out of range", t.text));
    }
    if (ec != std::errc() || end != last || !std::isfinite(t.number)) {
      return Error(t.loc, absl::StrFormat("malformed number '%s'", t.text));
    }
    if (t.number == 0) t.number = 0;  // fold -0 into 0
    t.kind = Token::Kind::kNumber;
    return t;
  }
  if (!IsSymbolStart(c)) {
    return Error(t.loc, absl::StrFormat("unexpected character %s", Describe(c)));
  }
  for (size_t i = 1; i < t.text.size(); ++i) {
    if (!IsSymbolChar(t.text[i])) {
      SourceLocation at = t.loc;
      at.column += static_cast<int>(i);
      return Error(at, absl::StrFormat("unexpected character %s in symbol", Describe(t.text[i])));
    }
  }
  t.kind = Token::Kind::kSymbol;
  return t;
}

}  // namespace mural::plans::internal
