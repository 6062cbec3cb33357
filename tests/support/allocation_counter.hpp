#pragma once
/// Counts every heap allocation of the test binary that includes this header (include it in ONE
/// file per binary: it replaces the global operator new), for the "no allocation in a step" tests.
/// AddressSanitizer brings its own operator new and delete: there the hook stays out,
/// AUV_COUNT_ALLOCATIONS is 0 and the tests do not check the count.
#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define AUV_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AUV_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef AUV_COUNT_ALLOCATIONS
#define AUV_COUNT_ALLOCATIONS 1
#endif
namespace {
std::atomic<std::size_t> g_allocations{0};
}
#if AUV_COUNT_ALLOCATIONS
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif
