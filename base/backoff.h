// How long a client waits before trying again: doubling from `first`, capped at `cap`, each
// wait drawn within +-50% (jitter), so many restarted workers neither hammer a coordinator
// that is coming back nor march in step, and none waits long after it is back (issue: a
// worker that started during a 60 s outage registered 17.7 s after the coordinator returned).
//
//   absl::BitGen gen;
//   for (int attempt = 0; !Try(); ++attempt) absl::SleepFor(Backoff(attempt, gen));
#ifndef MURAL_BASE_BACKOFF_H_
#define MURAL_BASE_BACKOFF_H_

#include "absl/random/bit_gen_ref.h"
#include "absl/time/time.h"

namespace mural {

struct BackoffPolicy {
  absl::Duration first = absl::Milliseconds(100);
  absl::Duration cap = absl::Seconds(1);  // before jitter: every wait is at most 1.5 s
};

// The wait before try `attempt` + 1 (attempt counts from 0), in [0.5, 1.5] x
// min(cap, first * 2^attempt).
absl::Duration Backoff(int attempt, absl::BitGenRef gen, const BackoffPolicy& policy = {});

}  // namespace mural

#endif  // MURAL_BASE_BACKOFF_H_
