#include "core/common/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace taskseq::common {

int ResolveThreads(int requested, int count) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, std::min(requested > 0 ? requested : cores, count));
}

void ParallelFor(int count, int num_threads,
                 const std::function<void(int index, int worker)>& body) {
  if (count <= 0) return;
  std::atomic<int> next{0};
  const auto work = [&](int worker) {
    for (int i = next.fetch_add(1); i < count; i = next.fetch_add(1)) body(i, worker);
  };
  const int threads = ResolveThreads(num_threads, count);
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
  work(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace taskseq::common
