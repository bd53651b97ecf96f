#include "core/common/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace taskseq::common {

int ResolveThreads(int requested, int count) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int wanted = requested > 0 ? std::min(requested, kMaxThreads) : cores;
  return std::max(1, std::min(wanted, count));
}

void ParallelFor(int count, int num_threads,
                 const std::function<void(int index, int worker)>& body) {
  if (count <= 0) return;
  // 64 bits: each worker's last fetch_add goes past count, which must not wrap at INT_MAX.
  std::atomic<std::int64_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  const auto work = [&](int worker) {
    // An exception must not leave a worker thread (it would end the process): the first is
    // kept, the others' indices are left undone, and it is thrown again on the caller.
    try {
      for (std::int64_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
        body(static_cast<int>(i), worker);
      }
    } catch (...) {
      next.store(count);
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  const int threads = ResolveThreads(num_threads, count);
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int w = 1; w < threads; ++w) {
    try {
      pool.emplace_back(work, w);
    } catch (const std::system_error&) {
      break;  // The system has no more threads to give: fewer workers do it all.
    }
  }
  work(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace taskseq::common
