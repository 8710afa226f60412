// The allocation counter behind allocation_counter.hpp. Normally a replaced
// global operator new / delete. Under AddressSanitizer (.ci/sanitize, .ci/fuzz)
// the sanitizer's own allocator hooks count instead: they see every heap
// allocation, malloc and Eigen's aligned_malloc included, and replacing
// operator new there would mismatch the sanitizer's new/delete bookkeeping.
#include "support/allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define HITFLUX_COUNT_WITH_SANITIZER_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HITFLUX_COUNT_WITH_SANITIZER_HOOKS 1
#endif
#endif

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

long hitflux::test::allocation_count() noexcept {
  return g_allocations.load(std::memory_order_relaxed);
}

#if defined(HITFLUX_COUNT_WITH_SANITIZER_HOOKS)
#include <sanitizer/allocator_interface.h>

namespace {
void count_allocation(const volatile void*, std::size_t) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
void ignore_free(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(count_allocation, ignore_free);
}  // namespace

#else
// GCC 12 flags free() in a replaced operator delete as mismatched with the
// replaced operator new once both are inlined; they are a matched pair here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
// What the standard operator new does when malloc fails (std::abort without exceptions).
[[noreturn]] void out_of_memory() {
#if defined(__cpp_exceptions)
  throw std::bad_alloc();
#else
  std::abort();
#endif
}
}  // namespace
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  out_of_memory();
}
void* operator new[](std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  out_of_memory();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif
