// Counts heap allocations made by this thread between Begin() and End(): every operator new and
// every malloc/calloc/realloc/aligned allocation (the test executable that links alloc_counter.cpp
// replaces them). Used to prove that runtime calls never touch the heap.
#pragma once

namespace thrustlut::test {

class AllocationCounter {
 public:
  /// Starts counting on this thread (resets the count).
  static void Begin();
  /// Stops counting and returns the number of allocations since Begin().
  static long End();
};

}  // namespace thrustlut::test
