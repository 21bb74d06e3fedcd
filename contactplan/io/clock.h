// contactplan/io/clock.h
//
// Wall time for time limits and timings: a monotonic clock and the seconds since a point of it.
#pragma once

#include <chrono>

namespace contactplan::io {

using Clock = std::chrono::steady_clock;

// Seconds of wall time from `start` to now.
inline double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace contactplan::io
