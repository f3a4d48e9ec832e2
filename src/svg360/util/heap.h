// The process heap set up for the view loop (issue 20): one heap for every thread, its first
// part backed by transparent huge pages.
#pragma once

#include <cstddef>

namespace svg360 {

struct HeapSetup {
  size_t reserved_bytes = 0;  // heap made ready past the start-up heap (0: none)
  bool huge_pages = false;    // the kernel took MADV_HUGEPAGE for it
};

// Call first thing in main(), before any thread starts. Every view allocates and frees the same
// large buffers (per-sample labels, masks, face set-ups, textures), and on the 2-core VM we
// measure on a first-touch page fault costs ~7 us: 4 KiB pages made the kernel's fault path
// 8-20 % of a run. So (glibc's malloc; elsewhere a no-op but for the reservation):
//   - all threads share the main heap (M_ARENA_MAX 1): per-thread arenas are separate mappings
//     that grow and fault page by page;
//   - freed memory stays in the heap (trim threshold 512 MiB) and blocks up to 256 MiB come
//     from it, not from fresh mmaps that fault in again for every view;
//   - the heap is grown once by `reserve_bytes` (address space only: nothing is touched) and
//     that range is advised MADV_HUGEPAGE, so the kernel backs it with 2 MiB pages where the
//     transparent huge page mode is "madvise" (Debian's default) or "always".
// This is what GLIBC_TUNABLES=glibc.malloc.hugetlb=1:glibc.malloc.arena_max=1 does, without
// asking users to set it. The reservation is capped at a quarter of RLIMIT_AS, which
// `svg360 batch --item-memory` sets. Allocation addresses never reach the output: the same
// bytes with or without it.
HeapSetup PrepareHeap(size_t reserve_bytes = size_t(256) << 20);

}  // namespace svg360
