// Reading a whole input file that a user named: the one way every file of the project is
// read (specs, plans, traces, server configs, tokens, certificates).
//
//   absl::StatusOr<std::string> text = ReadSmallFile("plans/library/givengo.mpl");
//   if (!text.ok()) std::cerr << text.status().message() << "\n";  // "x.mpl: is a directory"
//
// A path names many things that are not files to read whole: /dev/zero never ends, a FIFO
// blocks until someone writes, a directory has no bytes. ReadSmallFile opens without
// blocking (O_NONBLOCK), looks at what it opened (fstat on the descriptor, so nothing can be
// swapped in between a check and the open), refuses everything but a regular file, and
// reads at most max_bytes + 1 bytes, so a file that grows while it is read is refused too.
// Errors, each naming the path first:
//   kNotFound          "PATH: No such file or directory" (and other reasons it is not there)
//   kPermissionDenied  "PATH: Permission denied"
//   kFailedPrecondition "PATH: is a directory", "PATH: not a regular file"
//   kResourceExhausted "PATH: over N bytes"
//   kDataLoss          "PATH: cannot read: REASON" (an I/O error after the open)
// None is kInvalidArgument: callers keep that code for a file that reads but whose content
// is wrong (the CLI exits 2 for the first kind, 1 for the second). Thread-safe.
#ifndef MURAL_BASE_READ_FILE_H_
#define MURAL_BASE_READ_FILE_H_

#include <cstddef>
#include <string>

#include "absl/status/statusor.h"

namespace mural {

// 64 MiB: the plan parser's own bound (a plan of ~200k cases); specs, traces and
// certificates are far smaller.
inline constexpr size_t kMaxInputFileBytes = size_t{64} << 20;
// Token and address files hold one short line.
inline constexpr size_t kMaxLineFileBytes = size_t{64} << 10;

// The bytes of the regular file at `path`, at most `max_bytes` of them.
absl::StatusOr<std::string> ReadSmallFile(const std::string& path,
                                          size_t max_bytes = kMaxInputFileBytes);

// The first line of the file at `path` (up to the first '\n'), surrounding whitespace
// stripped; "" for an empty file. Read with ReadSmallFile and its errors.
absl::StatusOr<std::string> ReadFirstLine(const std::string& path,
                                          size_t max_bytes = kMaxLineFileBytes);

}  // namespace mural

#endif  // MURAL_BASE_READ_FILE_H_
