// Under the `tsan` preset, the annotations of base/tsan make Abseil's mutexes visible to
// ThreadSanitizer: counting under a lock, Await and CondVar hand-offs must draw no report
// (TSan then fails the test's process). In other builds this is a plain locking test.
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "gtest/gtest.h"

namespace {

TEST(TsanMutexTest, LockAwaitAndCondVarHandOffsAreSynchronized) {
  absl::Mutex mu;
  absl::CondVar cv;
  int counter = 0;     // guarded by mu
  int handed = 0;      // written under mu, read after Await
  bool ready = false;  // guarded by mu
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 5000; ++i) {
        absl::MutexLock lock(&mu);
        ++counter;
      }
    });
  }
  std::thread producer([&] {
    absl::MutexLock lock(&mu);
    handed = 42;
    ready = true;
  });
  {
    absl::MutexLock lock(&mu);
    auto is_ready = [&]() { return ready; };
    mu.AwaitWithTimeout(absl::Condition(&is_ready), absl::Seconds(30));
    EXPECT_EQ(handed, 42);
  }
  producer.join();
  std::thread signaller([&] {
    absl::MutexLock lock(&mu);
    handed = 7;
    ready = false;
    cv.Signal();
  });
  {
    absl::MutexLock lock(&mu);
    while (ready) cv.WaitWithTimeout(&mu, absl::Seconds(30));
    EXPECT_EQ(handed, 7);
  }
  signaller.join();
  for (std::thread& t : threads) t.join();
  absl::MutexLock lock(&mu);
  EXPECT_EQ(counter, 20000);
}

}  // namespace
