// The cores a container's CPU limit allows, read from its cgroup: what `mural-worker
// --threads auto` runs. A pod limited to 1.5 CPUs that ran one thread per core of a
// 64-core node would be throttled all the time; one thread per allowed core is not.
//
//   absl::StatusOr<int> cores = mural::CgroupCores("/sys/fs/cgroup", hardware_cores);
//
// Every result is in [1, cores]: a quota is rounded up (1.5 CPUs -> 2 threads), no quota
// ("max", or -1 in cgroup v1) gives `cores`. Errors name the file and what is wrong with it.
#ifndef MURAL_BASE_CPU_QUOTA_H_
#define MURAL_BASE_CPU_QUOTA_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace mural {

// cgroup v2's cpu.max: "QUOTA PERIOD" (microseconds) or "max PERIOD". `path` is for errors.
absl::StatusOr<int> CoresFromCpuMax(absl::string_view contents, absl::string_view path, int cores);

// cgroup v1's cpu.cfs_quota_us (-1: no quota) and cpu.cfs_period_us, at their paths.
absl::StatusOr<int> CoresFromCfsQuota(absl::string_view quota, absl::string_view quota_path,
                                      absl::string_view period, absl::string_view period_path,
                                      int cores);

// The limit of the cgroup mounted at `root`: ROOT/cpu.max (v2), else ROOT/cpu/cpu.cfs_quota_us
// and cpu.cfs_period_us (v1); `cores` when neither is there (no cgroup CPU controller, or
// the root cgroup, which has no limit). A file that is there but unreadable or malformed is
// an error naming it.
absl::StatusOr<int> CgroupCores(const std::string& root, int cores);

}  // namespace mural

#endif  // MURAL_BASE_CPU_QUOTA_H_
