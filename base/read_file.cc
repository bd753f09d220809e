#include "base/read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "base/status_macros.h"

namespace mural {
namespace {

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string Reason(const std::string& path, int err) {
  return absl::StrCat(path, ": ", std::strerror(err));
}

// What a file of mode `mode` is, when it is not something to read whole.
absl::Status Refuse(const std::string& path, mode_t mode) {
  if (S_ISDIR(mode)) return absl::FailedPreconditionError(absl::StrCat(path, ": is a directory"));
  return absl::FailedPreconditionError(absl::StrCat(path, ": not a regular file"));
}

absl::Status OpenFailed(const std::string& path, int err) {
  switch (err) {
    case ENOENT:
      return absl::NotFoundError(Reason(path, err));
    case EACCES:
    case EPERM:
      return absl::PermissionDeniedError(Reason(path, err));
    case EMFILE:
    case ENFILE:
    case ENOMEM:
      return absl::ResourceExhaustedError(Reason(path, err));
    default:
      break;
  }
  // A socket cannot be opened at all (ENXIO): still say what it is. This stat only words
  // the error; nothing is read after it.
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) return Refuse(path, st.st_mode);
  return absl::NotFoundError(Reason(path, err));
}

}  // namespace

absl::StatusOr<std::string> ReadSmallFile(const std::string& path, size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting for one.
  const Descriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (fd.get() < 0) return OpenFailed(path, errno);
  struct stat st;
  if (::fstat(fd.get(), &st) != 0) {
    return absl::DataLossError(absl::StrCat(path, ": cannot read: ", std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode)) return Refuse(path, st.st_mode);
  const auto over = [&] {
    return absl::ResourceExhaustedError(absl::StrCat(path, ": over ", max_bytes, " bytes"));
  };
  if (st.st_size > 0 && static_cast<uintmax_t>(st.st_size) > max_bytes) return over();

  // Read up to one byte past the limit: a file that grew since the fstat (or a /proc file,
  // whose size says 0) is still held to it.
  const size_t cap = max_bytes == std::numeric_limits<size_t>::max() ? max_bytes : max_bytes + 1;
  std::string text;
  text.reserve(std::min(cap, static_cast<size_t>(std::max<off_t>(st.st_size, 0)) + 1));
  char buffer[1 << 16];
  while (text.size() < cap) {
    const size_t want = std::min(sizeof buffer, cap - text.size());
    const ssize_t n = ::read(fd.get(), buffer, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::DataLossError(absl::StrCat(path, ": cannot read: ", std::strerror(errno)));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<size_t>(n));
  }
  if (text.size() > max_bytes) return over();
  return text;
}

absl::StatusOr<std::string> ReadFirstLine(const std::string& path, size_t max_bytes) {
  MURAL_ASSIGN_OR_RETURN(const std::string text, ReadSmallFile(path, max_bytes));
  const absl::string_view line = absl::string_view(text).substr(0, text.find('\n'));
  return std::string(absl::StripAsciiWhitespace(line));
}

}  // namespace mural
