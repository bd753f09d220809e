// Caller input inside an error message, bounded: at most `max` bytes of it, with the size of
// what was left out. An error must never carry a caller's 10 MiB back to them (a client would
// see RESOURCE_EXHAUSTED instead of the real reason), nor control bytes into a log.
//
//   QuoteInput("sha256:abc")          -> "\"sha256:abc\""
//   QuoteInput(std::string(1 << 20, 'x')) -> "\"xxx...x\"... (1048576 bytes)"
#ifndef MURAL_BASE_QUOTE_H_
#define MURAL_BASE_QUOTE_H_

#include <cstddef>
#include <string>

#include "absl/strings/string_view.h"

namespace mural {

std::string QuoteInput(absl::string_view input, size_t max = 100);

// A message cut to `max` bytes (on a UTF-8 boundary), marked when it was cut.
std::string BoundedMessage(absl::string_view message, size_t max = 4096);

}  // namespace mural

#endif  // MURAL_BASE_QUOTE_H_
