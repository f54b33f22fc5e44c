#pragma once
// Wall-clock seconds for the statistics integrators and simulations report.
#include <chrono>

namespace malha {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace malha
