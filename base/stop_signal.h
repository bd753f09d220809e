// How a daemon learns it should stop: SIGINT and SIGTERM set one process-wide flag that its
// loops poll. Install the handlers before printing the line that says the daemon is ready:
// a supervisor (a test, `mural cluster up`, Kubernetes) may send SIGTERM the moment it reads
// that line, and it must get a clean stop, not the default death.
//
//   mural::InstallStopSignals();
//   std::cout << "listening on ..." << std::endl;
//   while (!mural::StopRequested()) Serve();
#ifndef MURAL_BASE_STOP_SIGNAL_H_
#define MURAL_BASE_STOP_SIGNAL_H_

#include <atomic>

namespace mural {

// Blocks SIGINT and SIGTERM in the calling thread and so in every thread it creates after:
// call it first in main(), before any library starts a thread, so that InstallStopSignals
// (which unblocks them in its own thread) makes that thread the only one that takes them.
// A signal the kernel hands to some library thread blocked in a futex is, under
// ThreadSanitizer, never run (TSan runs a handler only when the thread enters or leaves a
// function it intercepts): a coordinator under TSan once slept on through its SIGTERM.
void BlockStopSignals();
// SIGINT and SIGTERM set StopFlag() (the handler only stores to a lock-free atomic); they
// are unblocked in the calling thread.
void InstallStopSignals();
// The flag itself: for code that takes one (sim::UdpServer::Run), and for a daemon that
// decides by itself to stop (a worker refused for good).
std::atomic<bool>& StopFlag();
inline bool StopRequested() { return StopFlag().load(); }

}  // namespace mural

#endif  // MURAL_BASE_STOP_SIGNAL_H_
