#pragma once
/// \file allocation_counter.hpp
/// A counting global operator new for the tests that show a step does not touch the heap.
///
///     #include "allocation_counter.hpp"   // in exactly one source file of the test executable
///     const long before = snakecpp::test::allocations();
///     step();
///     EXPECT_EQ(snakecpp::test::allocations() - before, 0);
///
/// \warning This header replaces the global operator new and delete of the whole executable: include it in one
/// translation unit only (each such test is its own executable in cpp/tests/CMakeLists.txt), and pair every
/// "no allocation" check with one that allocates on purpose, so the counter is known to be live.
#include <atomic>
#include <cstdlib>
#include <new>

namespace snakecpp::test {
namespace detail {
inline std::atomic<long>& allocation_count() {
  static std::atomic<long> count{0};
  return count;
}
}  // namespace detail

/// Calls of the global operator new so far in this process.
inline long allocations() { return detail::allocation_count().load(); }
}  // namespace snakecpp::test

void* operator new(std::size_t size) {
  ++snakecpp::test::detail::allocation_count();
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
