#include "svg360/util/heap.h"

#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

namespace svg360 {

namespace {

constexpr size_t kHugePage = size_t(2) << 20;
// Blocks below this come from the heap: a 2048 px view's per-sample ids are 128 MiB, and one
// fresh mmap for them per view made that size 2x slower (page faults).
constexpr int kMmapThreshold = 256 << 20;
constexpr int kProbeBytes = 16 << 20;
constexpr int kTrimThreshold = 512 << 20;
constexpr int kDefaultTopPad = 128 << 10;     // glibc's DEFAULT_TOP_PAD

uintptr_t Brk() { return reinterpret_cast<uintptr_t>(sbrk(0)); }

}  // namespace

HeapSetup PrepareHeap(size_t reserve_bytes) {
  HeapSetup setup;
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
  rlimit address_space{};
  if (getrlimit(RLIMIT_AS, &address_space) == 0 && address_space.rlim_cur != RLIM_INFINITY)
    reserve_bytes = std::min<size_t>(reserve_bytes, size_t(address_space.rlim_cur / 4));
  reserve_bytes = std::min<size_t>(reserve_bytes, size_t(1) << 30);
  if (reserve_bytes < 4 * kHugePage) return setup;
  // Grow the heap once by the reservation: with M_TOP_PAD, the first allocation the top chunk
  // cannot serve extends the heap by the pad as well. Blocks below the mmap threshold come from
  // the heap; only their headers are written.
  const uintptr_t before = Brk();
  mallopt(M_TOP_PAD, int(reserve_bytes));
  std::vector<void*> probes;
  for (int i = 0; i < 8 && Brk() - before < reserve_bytes; ++i) {
    void* probe = std::malloc(size_t(kProbeBytes));
    if (!probe) break;
    probes.push_back(probe);
  }
  for (void* probe : probes) std::free(probe);  // back into the top chunk: trimmed only past 512 MiB
  mallopt(M_TOP_PAD, kDefaultTopPad);
  const uintptr_t after = Brk();
  if (after <= before) return setup;  // no sbrk heap (a replaced allocator, or brk refused)
  const uintptr_t page = uintptr_t(sysconf(_SC_PAGESIZE));
  const uintptr_t from = (before + page - 1) / page * page;
  if (after <= from + 4 * kHugePage) return setup;
  setup.reserved_bytes = size_t(after - from);
  setup.huge_pages = madvise(reinterpret_cast<void*>(from), size_t(after - from), MADV_HUGEPAGE) == 0;
  return setup;
}

}  // namespace svg360
