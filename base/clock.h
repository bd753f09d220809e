// Time as a component sees it, injected: the real clock in the daemons, a clock the test
// moves by hand in the fault tests, so that "the lease lapsed" is a step of the test and not
// a race with a loaded (or sanitized) machine.
//
//   ManualClock clock;
//   Coordinator c(store, {.lease = absl::Seconds(20), .clock = &clock});
//   clock.Advance(absl::Seconds(21));  // every lease granted so far has lapsed
//
// Only reading the time goes through a Clock; waiting (condition variables, sleeps) stays
// real, so a component on a ManualClock still wakes up and looks again.
#ifndef MURAL_BASE_CLOCK_H_
#define MURAL_BASE_CLOCK_H_

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace mural {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual absl::Time Now() = 0;
  // absl::Now(); never destroyed.
  static Clock* Real();
};

// Stands still until advanced. Thread-safe.
class ManualClock : public Clock {
 public:
  // Starts at a fixed instant (2026-01-01 UTC), the same in every run.
  ManualClock() = default;
  absl::Time Now() override {
    absl::MutexLock lock(&mu_);
    return now_;
  }
  void Advance(absl::Duration d) {
    absl::MutexLock lock(&mu_);
    now_ += d;
  }

 private:
  absl::Mutex mu_;
  absl::Time now_ ABSL_GUARDED_BY(mu_) = absl::FromUnixSeconds(1767225600);
};

}  // namespace mural

#endif  // MURAL_BASE_CLOCK_H_
