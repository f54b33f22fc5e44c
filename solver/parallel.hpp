#pragma once
// How many threads the solver's kernels run on (OpenMP's team; one where the build has no
// OpenMP). Every kernel gives bit-identical results for any count: elements are evaluated in
// parallel, but their contributions are added per DOF in one fixed order, and sums of
// energies are taken over fixed chunks in a fixed order (solver/terms/row_blocks.hpp).
namespace malha {

/// Threads the kernels use from now on; 0 restores the default (OpenMP's, or the
/// OMP_NUM_THREADS environment variable). Not to be called while a kernel runs.
void set_threads(int threads);
/// Threads the kernels use.
int threads();
/// The cores this machine offers (what the default uses).
int available_threads();
/// Whether this build runs kernels on several threads (built with OpenMP).
bool threaded_build();

}  // namespace malha
