#include "svg360/util/heap.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace svg360 {
namespace {

// The VmFlags line of the mapping in /proc/self/smaps that holds `address` ("" if none).
std::string VmFlagsAt(const void* address) {
  std::ifstream smaps("/proc/self/smaps");
  const uintptr_t at = reinterpret_cast<uintptr_t>(address);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream header(line);
    if (header >> std::hex >> begin >> dash >> end && dash == '-' && line.find(':') > line.find(' ')) {
      inside = begin <= at && at < end;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

TEST(Heap, LaterBlocksComeFromTheReservedHugePageRange) {
  const HeapSetup setup = PrepareHeap(size_t(64) << 20);
  if (setup.reserved_bytes == 0) GTEST_SKIP() << "no sbrk heap here (another allocator, e.g. a sanitizer's)";
  EXPECT_GE(setup.reserved_bytes, size_t(60) << 20);
  // A 16 MiB block (under the 256 MiB mmap threshold) is served from the heap, not mmapped. It
  // may begin in the top chunk left below the reservation: its middle is inside it.
  char* block = static_cast<char*>(std::malloc(size_t(16) << 20));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, size_t(16) << 20);
  const std::string flags = VmFlagsAt(block + (size_t(8) << 20));
  EXPECT_NE(flags, "") << "the block is in no mapping of /proc/self/smaps";
  // Where the kernel offers transparent huge pages at all, the range must be advised for them.
  std::ifstream mode_file("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(mode_file, mode);
  if (!mode.empty() && mode.find("[never]") == std::string::npos) {
    EXPECT_TRUE(setup.huge_pages) << mode;
    EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
  }
  std::free(block);
}

// In a child: PrepareHeap under a 16 MiB RLIMIT_AS; exits 0 when it left the heap alone.
[[noreturn]] void PrepareHeapUnderTightLimit() {
  const rlimit limit{rlim_t(16) << 20, rlim_t(16) << 20};
  setrlimit(RLIMIT_AS, &limit);
  const HeapSetup setup = PrepareHeap();
  std::_Exit(setup.reserved_bytes == 0 && !setup.huge_pages ? 0 : 1);
}

TEST(Heap, ReservesNothingUnderATightAddressSpaceLimit) {
  // svg360 batch --item-memory sets RLIMIT_AS: a quarter of 16 MiB is below the smallest
  // reservation, so the heap is left as it is.
  EXPECT_EXIT(PrepareHeapUnderTightLimit(), testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace svg360
