// contactplan/testing/counting_allocator.h
//
// Counts heap allocations in tests. Linking contactplan_testing replaces the global operator new
// and, outside sanitizer builds, the C allocation functions (Eigen allocates with std::malloc,
// MuJoCo with malloc), forwarding to glibc's __libc_* entry points. Sanitizer runtimes own malloc,
// so there only operator new is counted.
#pragma once

#include <functional>

namespace contactplan::testing {

// Heap allocations made while `body` runs (on any thread).
long CountAllocations(const std::function<void()>& body);

// Whether malloc, calloc, realloc and the aligned variants are counted too (not under sanitizers).
bool CountsMalloc();

}  // namespace contactplan::testing
