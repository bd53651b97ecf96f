#pragma once

/// @file
/// The one thread pool of the core: indices handed out one at a time to a few workers.
/// Callers make results independent of the thread count by writing each index's result to
/// its own slot and keeping per-worker scratch space by worker number.

#include <functional>

namespace taskseq::common {

/// Most threads ParallelFor starts, whatever is asked.
inline constexpr int kMaxThreads = 256;

/// Threads to use for `requested` (0: all cores) and `count` items: at least 1, at most count
/// and kMaxThreads.
int ResolveThreads(int requested, int count);

/// Calls body(index, worker) once for each index in [0, count), on ResolveThreads(num_threads,
/// count) workers numbered from 0 (worker 0 is the calling thread). Returns when all are done.
/// When the system cannot start a thread, fewer workers share the work. An exception thrown
/// by `body` stops the handing out of indices and is rethrown here once all workers stopped.
void ParallelFor(int count, int num_threads,
                 const std::function<void(int index, int worker)>& body);

}  // namespace taskseq::common
