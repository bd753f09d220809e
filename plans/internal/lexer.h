// Tokens of MuRAL-PL text: parentheses, symbols and numbers; `;` comments and whitespace
// are skipped. Internal to plans/: the parser is its only user.
#ifndef MURAL_PLANS_INTERNAL_LEXER_H_
#define MURAL_PLANS_INTERNAL_LEXER_H_

#include <string>

#include "absl/strings/string_view.h"
#include "plans/model.h"

namespace mural::plans::internal {

struct Token {
  enum class Kind { kOpen, kClose, kSymbol, kNumber, kEnd, kError };
  Kind kind = Kind::kEnd;
  absl::string_view text;  // the token's bytes in the source (empty for kEnd)
  double number = 0;       // kNumber only
  SourceLocation loc;
};

// Splits source text into tokens on demand. Never reads past the end, never allocates
// per token. On a bad byte or malformed number it returns a kError token and error()
// says why; the caller stops there.
class Lexer {
 public:
  static constexpr size_t kMaxTokenLength = 128;

  explicit Lexer(absl::string_view source) : src_(source) {}

  Token Next();
  const std::string& error() const { return error_; }

 private:
  SourceLocation Here() const { return {line_, static_cast<int>(pos_ - line_start_) + 1}; }
  Token Error(SourceLocation loc, std::string message);

  absl::string_view src_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  int line_ = 1;
  std::string error_;
};

}  // namespace mural::plans::internal

#endif  // MURAL_PLANS_INTERNAL_LEXER_H_
