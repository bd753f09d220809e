#include "base/quote.h"

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace mural {
namespace {

// The length of the longest prefix of s within max bytes that ends on a UTF-8 boundary.
size_t Utf8Prefix(absl::string_view s, size_t max) {
  if (s.size() <= max) return s.size();
  size_t n = max;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return n;
}

}  // namespace

std::string QuoteInput(absl::string_view input, size_t max) {
  const size_t n = Utf8Prefix(input, max);
  std::string out = absl::StrCat("\"", absl::CHexEscape(std::string(input.substr(0, n))), "\"");
  if (n < input.size()) absl::StrAppend(&out, "... (", input.size(), " bytes)");
  return out;
}

std::string BoundedMessage(absl::string_view message, size_t max) {
  if (message.size() <= max) return std::string(message);
  return absl::StrCat(std::string(message.substr(0, Utf8Prefix(message, max))), "... (cut at ", max,
                      " of ", message.size(), " bytes)");
}

}  // namespace mural
