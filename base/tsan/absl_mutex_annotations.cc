// ThreadSanitizer cannot see Debian's Abseil mutexes: libabsl_synchronization.so was not
// built with -fsanitize=thread, so its lock and unlock are plain atomics TSan never observes
// and every access guarded by an absl::Mutex is reported as a race. Linked into the `tsan`
// build only (MURAL_TSAN), this file defines the Mutex and CondVar entry points our code
// calls, forwards each to the library's own (dlsym RTLD_NEXT) and tells TSan what happened:
// acquire after a lock is held, release before it is let go (Await and CondVar::Wait let
// go and take it again). That is the happens-before the mutex gives; lock-order checks are
// not modelled. tests/base/tsan_mutex_test.cc fails if these stop matching the library.
#include <dlfcn.h>
#include <sanitizer/tsan_interface.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "absl/synchronization/mutex.h"

#define MURAL_STR2(x) #x
#define MURAL_STR(x) MURAL_STR2(x)
static_assert(std::strlen(MURAL_STR(ABSL_OPTION_INLINE_NAMESPACE_NAME)) == 7 &&
                  MURAL_STR(ABSL_OPTION_INLINE_NAMESPACE_NAME)[0] == 'd',
              "the mangled names below are for Abseil's inline namespace debian3");
#define ABSL_MUTEX(name) "_ZN4absl7debian35Mutex" name
#define ABSL_CONDVAR(name) "_ZN4absl7debian37CondVar" name

namespace {

template <typename F>
F Real(const char* symbol) {
  void* f = dlsym(RTLD_NEXT, symbol);
  if (!f) {
    std::fprintf(stderr, "tsan annotations: %s not found in Abseil\n", symbol);
    std::abort();
  }
  return reinterpret_cast<F>(f);
}

void Acquired(const absl::Mutex* mu) { __tsan_acquire(const_cast<absl::Mutex*>(mu)); }
void Releasing(const absl::Mutex* mu) { __tsan_release(const_cast<absl::Mutex*>(mu)); }

// A condition is evaluated with the mutex held, but inside the library (before a waiter
// blocks, when it wakes, and by an unlocking thread on a waiter's behalf), with lock and
// unlock around it that TSan does not see: each evaluation is bracketed by an acquire and a
// release of its own.
struct Guarded {
  absl::Mutex* mu;
  const absl::Condition* c;
};
bool EvalHeld(Guarded* g) {
  Acquired(g->mu);
  const bool holds = g->c->Eval();
  Releasing(g->mu);
  return holds;
}

}  // namespace

// Each wrapper: declared with the library's mangled name (so calls from our code bind here),
// defined in terms of the real one.
#define WRAP_VOID(fn, symbol, before, after)                 \
  void fn(absl::Mutex* mu) __asm__(symbol);                  \
  void fn(absl::Mutex* mu) {                                 \
    static auto real = Real<void (*)(absl::Mutex*)>(symbol); \
    before;                                                  \
    real(mu);                                                \
    after;                                                   \
  }

WRAP_VOID(MuLock, ABSL_MUTEX("4LockEv"), (void)0, Acquired(mu))
WRAP_VOID(MuReaderLock, ABSL_MUTEX("10ReaderLockEv"), (void)0, Acquired(mu))
WRAP_VOID(MuUnlock, ABSL_MUTEX("6UnlockEv"), Releasing(mu), (void)0)
WRAP_VOID(MuReaderUnlock, ABSL_MUTEX("12ReaderUnlockEv"), Releasing(mu), (void)0)

#define WRAP_TRY(fn, symbol)                                 \
  bool fn(absl::Mutex* mu) __asm__(symbol);                  \
  bool fn(absl::Mutex* mu) {                                 \
    static auto real = Real<bool (*)(absl::Mutex*)>(symbol); \
    const bool got = real(mu);                               \
    if (got) Acquired(mu);                                   \
    return got;                                              \
  }
WRAP_TRY(MuTryLock, ABSL_MUTEX("7TryLockEv"))
WRAP_TRY(MuReaderTryLock, ABSL_MUTEX("13ReaderTryLockEv"))

// Lock when a condition holds: acquired on return.
void MuLockWhen(absl::Mutex* mu,
                const absl::Condition& c) __asm__(ABSL_MUTEX("8LockWhenERKNS0_9ConditionE"));
void MuLockWhen(absl::Mutex* mu, const absl::Condition& c) {
  static auto real = Real<void (*)(absl::Mutex*, const absl::Condition&)>(
      ABSL_MUTEX("8LockWhenERKNS0_9ConditionE"));
  Guarded g{mu, &c};
  real(mu, absl::Condition(&EvalHeld, &g));
  Acquired(mu);
}
void MuReaderLockWhen(absl::Mutex* mu, const absl::Condition& c) __asm__(
    ABSL_MUTEX("14ReaderLockWhenERKNS0_9ConditionE"));
void MuReaderLockWhen(absl::Mutex* mu, const absl::Condition& c) {
  static auto real = Real<void (*)(absl::Mutex*, const absl::Condition&)>(
      ABSL_MUTEX("14ReaderLockWhenERKNS0_9ConditionE"));
  Guarded g{mu, &c};
  real(mu, absl::Condition(&EvalHeld, &g));
  Acquired(mu);
}

#define WRAP_TIMED(fn, symbol, T, before)                                               \
  bool fn(absl::Mutex* mu, const absl::Condition& c, T t) __asm__(symbol);              \
  bool fn(absl::Mutex* mu, const absl::Condition& c, T t) {                             \
    static auto real = Real<bool (*)(absl::Mutex*, const absl::Condition&, T)>(symbol); \
    Guarded g{mu, &c};                                                                  \
    const absl::Condition visible(&EvalHeld, &g); /* written before the release */      \
    before;                                                                             \
    const bool r = real(mu, visible, t);                                                \
    Acquired(mu);                                                                       \
    return r;                                                                           \
  }
WRAP_TIMED(MuLockWhenWithTimeout,
           ABSL_MUTEX("19LockWhenWithTimeoutERKNS0_9ConditionENS0_8DurationE"), absl::Duration,
           (void)0)
WRAP_TIMED(MuLockWhenWithDeadline, ABSL_MUTEX("20LockWhenWithDeadlineERKNS0_9ConditionENS0_4TimeE"),
           absl::Time, (void)0)
WRAP_TIMED(MuReaderLockWhenWithTimeout,
           ABSL_MUTEX("25ReaderLockWhenWithTimeoutERKNS0_9ConditionENS0_8DurationE"),
           absl::Duration, (void)0)
WRAP_TIMED(MuReaderLockWhenWithDeadline,
           ABSL_MUTEX("26ReaderLockWhenWithDeadlineERKNS0_9ConditionENS0_4TimeE"), absl::Time,
           (void)0)
// Await lets the mutex go while it waits and holds it again on return.
WRAP_TIMED(MuAwaitWithTimeout, ABSL_MUTEX("16AwaitWithTimeoutERKNS0_9ConditionENS0_8DurationE"),
           absl::Duration, Releasing(mu))
WRAP_TIMED(MuAwaitWithDeadline, ABSL_MUTEX("17AwaitWithDeadlineERKNS0_9ConditionENS0_4TimeE"),
           absl::Time, Releasing(mu))

void MuAwait(absl::Mutex* mu,
             const absl::Condition& c) __asm__(ABSL_MUTEX("5AwaitERKNS0_9ConditionE"));
void MuAwait(absl::Mutex* mu, const absl::Condition& c) {
  static auto real =
      Real<void (*)(absl::Mutex*, const absl::Condition&)>(ABSL_MUTEX("5AwaitERKNS0_9ConditionE"));
  Guarded g{mu, &c};
  const absl::Condition visible(&EvalHeld, &g);  // written before the release
  Releasing(mu);
  real(mu, visible);
  Acquired(mu);
}

void CvWait(absl::CondVar* cv, absl::Mutex* mu) __asm__(ABSL_CONDVAR("4WaitEPNS0_5MutexE"));
void CvWait(absl::CondVar* cv, absl::Mutex* mu) {
  static auto real =
      Real<void (*)(absl::CondVar*, absl::Mutex*)>(ABSL_CONDVAR("4WaitEPNS0_5MutexE"));
  Releasing(mu);
  real(cv, mu);
  Acquired(mu);
}
#define WRAP_CV_TIMED(fn, symbol, T)                                            \
  bool fn(absl::CondVar* cv, absl::Mutex* mu, T t) __asm__(symbol);             \
  bool fn(absl::CondVar* cv, absl::Mutex* mu, T t) {                            \
    static auto real = Real<bool (*)(absl::CondVar*, absl::Mutex*, T)>(symbol); \
    Releasing(mu);                                                              \
    const bool r = real(cv, mu, t);                                             \
    Acquired(mu);                                                               \
    return r;                                                                   \
  }
WRAP_CV_TIMED(CvWaitWithTimeout, ABSL_CONDVAR("15WaitWithTimeoutEPNS0_5MutexENS0_8DurationE"),
              absl::Duration)
WRAP_CV_TIMED(CvWaitWithDeadline, ABSL_CONDVAR("16WaitWithDeadlineEPNS0_5MutexENS0_4TimeE"),
              absl::Time)

// ReleasableMutexLock::Release unlocks inside the library: its mutex is its first member.
void RmlRelease(absl::ReleasableMutexLock* lock) __asm__(
    "_ZN4absl7debian319ReleasableMutexLock7ReleaseEv");
void RmlRelease(absl::ReleasableMutexLock* lock) {
  static auto real =
      Real<void (*)(absl::ReleasableMutexLock*)>("_ZN4absl7debian319ReleasableMutexLock7ReleaseEv");
  Releasing(*reinterpret_cast<absl::Mutex**>(lock));
  real(lock);
}

// Abseil's deadlock detection keeps a graph of locks in the (uninstrumented) library, shared
// by every thread without locks TSan can see: off in this build, whose job is races.
namespace {
[[maybe_unused]] const bool kNoDeadlockGraph = [] {
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  return true;
}();
}  // namespace
