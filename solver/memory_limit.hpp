#pragma once
// The memory a run may use: MALHA_MAX_MEMORY_BYTES, or the least of what the machine has
// available now (MemAvailable), what the process's memory cgroup has left (v1 or v2) and the
// address space its RLIMIT_AS leaves it. Estimates are checked against it before the memory
// is allocated.
namespace malha {

/// In bytes; infinity when none of them says. Throws Error for a
/// malformed MALHA_MAX_MEMORY_BYTES.
double memory_limit();

}  // namespace malha
