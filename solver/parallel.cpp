#include "malha/solver/parallel.hpp"

#include <array>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace malha {

namespace {
int g_threads = 1;
}  // namespace

void set_threads(int threads) {
#ifdef _OPENMP
  g_threads = threads > 0 ? threads : 1;
#else
  (void)threads;
#endif
}

int threads() { return g_threads; }

double* scratch(int which, std::size_t size) {
  thread_local std::array<std::vector<double>, kScratchArrays> arrays;
  std::vector<double>& a = arrays.at(static_cast<std::size_t>(which));
  if (a.size() < size) a.resize(size);
  return a.data();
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
