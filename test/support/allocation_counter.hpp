// Heap allocations counted by a replaced global operator new
// (allocation_counter.cpp): link that file into a test executable of its own,
// since the replacement applies to the whole program.
#pragma once

namespace hitflux::test {

/// Calls of the global operator new / new[] since the program started.
long allocation_count() noexcept;

}  // namespace hitflux::test
