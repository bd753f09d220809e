// A small reader for the Soccer Server's text protocol: parenthesised lists of symbols,
// numbers and double-quoted strings, e.g. `(see 3 ((f c) 9.4 0 -0.188 0) ((b) 49.4 37))`.
//
//   absl::StatusOr<SExpr> e = ParseSExpr("(dash 100 -30)");
//   e->list[0].atom == "dash"; e->list[1].AsNumber() == 100
//
// Bounds: at most kMaxDepth nesting levels and kMaxBytes of input, so a hostile datagram
// cannot exhaust the stack or memory. Thread-safe: no shared state.
#ifndef MURAL_SIM_PROTOCOL_SEXPR_H_
#define MURAL_SIM_PROTOCOL_SEXPR_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace mural::protocol {

struct SExpr {
  enum class Kind { kAtom, kString, kList };
  Kind kind = Kind::kAtom;
  std::string atom;         // kAtom: the token; kString: the unquoted text
  std::vector<SExpr> list;  // kList

  bool is_atom() const { return kind == Kind::kAtom; }
  bool is_list() const { return kind == Kind::kList; }
  bool IsSymbol(absl::string_view s) const { return kind == Kind::kAtom && atom == s; }
  // The atom as a finite number, or nullopt.
  std::optional<double> AsNumber() const;
  // The list's first element when it is an atom ("dash" in (dash 100)), else "".
  absl::string_view Head() const;
};

inline constexpr int kMaxDepth = 16;
inline constexpr size_t kMaxBytes = 64 * 1024;

// Parses exactly one expression; trailing whitespace and NUL bytes are allowed (clients
// send NUL-terminated messages), anything else after it is an error.
absl::StatusOr<SExpr> ParseSExpr(absl::string_view text);

}  // namespace mural::protocol

#endif  // MURAL_SIM_PROTOCOL_SEXPR_H_
