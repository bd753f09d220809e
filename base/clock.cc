#include "base/clock.h"

namespace mural {
namespace {

class RealClock : public Clock {
 public:
  absl::Time Now() override { return absl::Now(); }
};

}  // namespace

Clock* Clock::Real() {
  static Clock* const real = new RealClock();
  return real;
}

}  // namespace mural
