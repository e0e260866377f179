#ifndef PALLETDOCK_SERVER_ALLOCATOR_TUNING_H_
#define PALLETDOCK_SERVER_ALLOCATOR_TUNING_H_

namespace palletdock::server {

// Keeps freed heap memory in the process instead of handing it back to the
// kernel after every request. glibc trims a thread's arena whenever more
// than 128 KB lies free at its top, which a 60 KB scan request followed by
// its reply does on every call: each trim is an madvise whose TLB shootdown
// interrupts the other cores' localizations, and the next request faults
// the same pages back in. Measured on the 2-core VM: Localize through the
// server 8 % faster (`palletctl bench`, A/B interleaved). The memory kept is
// the peak the bounded pool and message limits allow, which the process
// needs again at its next burst anyway.
//
// Call once at start, before any thread exists. Best effort: without glibc
// it does nothing.
void TuneAllocatorForServing();

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_ALLOCATOR_TUNING_H_
