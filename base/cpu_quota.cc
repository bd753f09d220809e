#include "base/cpu_quota.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/quote.h"
#include "base/read_file.h"

namespace mural {
namespace {

absl::Status Malformed(absl::string_view path, absl::string_view contents, absl::string_view want) {
  return absl::InvalidArgumentError(
      absl::StrCat(path, ": ", QuoteInput(absl::StripAsciiWhitespace(contents)), " is not ", want));
}

// ceil(quota / period) within [1, cores]; both positive.
int Ceil(int64_t quota, int64_t period, int cores) {
  const int64_t n = quota / period + (quota % period != 0 ? 1 : 0);
  return static_cast<int>(std::clamp<int64_t>(n, 1, std::max(1, cores)));
}

bool Positive(absl::string_view text, int64_t* out) {
  return absl::SimpleAtoi(text, out) && *out > 0;
}

}  // namespace

absl::StatusOr<int> CoresFromCpuMax(absl::string_view contents, absl::string_view path, int cores) {
  const std::vector<absl::string_view> fields =
      absl::StrSplit(absl::StripAsciiWhitespace(contents), ' ', absl::SkipEmpty());
  int64_t quota = 0, period = 0;
  if (fields.size() != 2 || !Positive(fields[1], &period) ||
      (fields[0] != "max" && !Positive(fields[0], &quota))) {
    return Malformed(path, contents, "\"QUOTA PERIOD\" or \"max PERIOD\"");
  }
  if (fields[0] == "max") return std::max(1, cores);
  return Ceil(quota, period, cores);
}

absl::StatusOr<int> CoresFromCfsQuota(absl::string_view quota, absl::string_view quota_path,
                                      absl::string_view period, absl::string_view period_path,
                                      int cores) {
  int64_t q = 0, p = 0;
  if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(quota), &q) || q == 0 || q < -1) {
    return Malformed(quota_path, quota, "a positive quota or -1");
  }
  if (!Positive(absl::StripAsciiWhitespace(period), &p)) {
    return Malformed(period_path, period, "a positive period");
  }
  if (q == -1) return std::max(1, cores);
  return Ceil(q, p, cores);
}

absl::StatusOr<int> CgroupCores(const std::string& root, int cores) {
  std::error_code ec;
  const std::string v2 = root + "/cpu.max";
  if (std::filesystem::exists(v2, ec)) {
    absl::StatusOr<std::string> text = ReadSmallFile(v2, kMaxLineFileBytes);
    if (!text.ok()) return text.status();
    return CoresFromCpuMax(*text, v2, cores);
  }
  const std::string quota_path = root + "/cpu/cpu.cfs_quota_us";
  const std::string period_path = root + "/cpu/cpu.cfs_period_us";
  if (!std::filesystem::exists(quota_path, ec)) return std::max(1, cores);
  absl::StatusOr<std::string> quota = ReadSmallFile(quota_path, kMaxLineFileBytes);
  if (!quota.ok()) return quota.status();
  absl::StatusOr<std::string> period = ReadSmallFile(period_path, kMaxLineFileBytes);
  if (!period.ok()) return period.status();
  return CoresFromCfsQuota(*quota, quota_path, *period, period_path, cores);
}

}  // namespace mural
