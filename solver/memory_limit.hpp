#pragma once
// The memory a run may use: MALHA_MAX_MEMORY_BYTES, or what the machine has available now
// (MemAvailable). Estimates are checked against it before the memory is allocated.
namespace malha {

/// In bytes; infinity when neither the variable nor /proc/meminfo says. Throws Error for a
/// malformed MALHA_MAX_MEMORY_BYTES.
double memory_limit();

}  // namespace malha
