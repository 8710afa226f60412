// Heap allocations counted by a replaced global operator new, or under
// AddressSanitizer by its allocator hooks (allocation_counter.cpp): link that
// file into a test executable of its own, since either applies to the whole
// program.
#pragma once

namespace hitflux::test {

/// Calls of the global operator new / new[] (under AddressSanitizer: heap
/// allocations of any kind) since the program started.
long allocation_count() noexcept;

}  // namespace hitflux::test
