#include "server/allocator_tuning.h"

// Any C library header defines __GLIBC__; without one the test below fails.
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace palletdock::server {

void TuneAllocatorForServing() {
#if defined(__GLIBC__)
  // Setting either value also stops glibc's own adjustment of the mmap
  // threshold, so both are set: blocks of up to 4 MiB (scans, encoded
  // images) come from the arenas, and up to 64 MiB may lie free in an arena
  // before it is trimmed.
  constexpr int kMmapThresholdBytes = 4 << 20;
  constexpr int kTrimThresholdBytes = 64 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
#endif
}

}  // namespace palletdock::server
