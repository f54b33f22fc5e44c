#include "solver/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace malha {

namespace {
int default_threads() {
#ifdef _OPENMP
  static const int initial = omp_get_max_threads();  // OMP_NUM_THREADS, or the cores
  return initial;
#else
  return 1;
#endif
}
}  // namespace

void set_threads(int threads) {
#ifdef _OPENMP
  const int initial = default_threads();
  omp_set_num_threads(threads > 0 ? threads : initial);
#else
  (void)threads;
#endif
}

int threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

bool threaded_build() {
#ifdef _OPENMP
  return true;
#else
  return false;
#endif
}

int available_threads() {
#ifdef _OPENMP
  return omp_get_num_procs();
#else
  return 1;
#endif
}

}  // namespace malha
