#include "core/common/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace taskseq::common {

namespace {

constexpr size_t kHugePage = size_t{2} << 20;
constexpr size_t kMaxBytes = size_t{1} << 48;  // more than any machine maps

size_t RoundUp(size_t bytes, size_t to) { return (bytes + to - 1) / to * to; }

}  // namespace

void* MapHugePages(size_t bytes) {
  if (bytes > kMaxBytes) throw std::bad_alloc();  // also keeps the rounding below from wrapping
  const size_t length = RoundUp(bytes, kHugePage);
  // mmap aligns to 4 KiB only: map a huge page more and trim both ends to 2 MiB.
  void* mapped =
      mmap(nullptr, length + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (mapped == MAP_FAILED) throw std::bad_alloc();
  char* const base = static_cast<char*>(mapped);
  const size_t head = (kHugePage - reinterpret_cast<uintptr_t>(base) % kHugePage) % kHugePage;
  char* const p = base + head;
  if (head > 0) munmap(base, head);
  munmap(p + length, kHugePage - head);
  // Advice only: where the kernel keeps huge pages off, the pages are ordinary ones.
  madvise(p, length, MADV_HUGEPAGE);
  return p;
}

void UnmapHugePages(void* p, size_t bytes) noexcept { munmap(p, RoundUp(bytes, kHugePage)); }

}  // namespace taskseq::common
