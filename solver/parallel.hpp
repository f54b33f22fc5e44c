#pragma once
// How many threads the solver's kernels run on (OpenMP; one where the build has none). One
// by default: on a machine whose cores are busy with other work a kernel's threads wait on each
// other at every loop's end (bench_kernels measured a 16^2 step 8-80 times slower on two threads
// than on one while two other processes ran), so more is asked for, not assumed; and a kernel
// with too little work for the threads to pay (fewer than BlockScatter::kMinParallelChunks chunks)
// runs on one whatever the count. Every kernel gives bit-identical results for any count:
// elements are evaluated in parallel, but their contributions are added per DOF in one fixed
// order, and sums of energies are taken over fixed chunks in a fixed order
// (solver/terms/block_scatter.hpp).
#include <cstddef>

namespace malha {

/// The kernels' scratch arrays (a buffer of per-element forces, per-element energies, ...): at
/// least `size` doubles of the calling thread's array number `which` (0 .. kScratchArrays - 1),
/// kept from one call to the next, so a step allocates nothing after its first, and two
/// simulations on two threads never share one. Its contents are whatever the last user left.
/// One kernel evaluation at a time per thread may use a given array. Their users: the grid
/// kernels 0 to 2, BlockScatter 3 (kBlockScatterScratch), the vertex normals' gather 4.
constexpr int kScratchArrays = 5;
double* scratch(int which, std::size_t size);

/// Threads the kernels use from now on; 0 restores the default, 1. Not to be called while a
/// kernel runs.
void set_threads(int threads);
/// Threads the kernels use.
int threads();
/// The cores this machine offers.
int available_threads();
/// Whether this build runs kernels on several threads (built with OpenMP).
bool threaded_build();

}  // namespace malha
