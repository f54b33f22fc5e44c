#pragma once
// Self-contact's loops over pairs and elements on the kernels' threads (solver/parallel.hpp),
// with results that do not depend on the thread count. Internal: included by the contact
// sources only, which are built with OpenMP where the build has it.
#include <cstddef>
#include <vector>

#include "malha/solver/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace malha::contact_detail {

// Fewer pairs than this are tested on one thread (a thread's start costs more than the work).
constexpr std::size_t kMinParallelPairs = 4096;

// visit(i, out) for i in [0, n) on the kernels' threads, each appending to a list of its own;
// the lists joined in thread order. A static schedule hands thread t the t-th contiguous block,
// so the result is the serial one, element for element, whatever the thread count.
template <class T, class Visit>
std::vector<T> collect(std::size_t n, Visit&& visit) {
  const int team = n >= kMinParallelPairs ? threads() : 1;
  std::vector<std::vector<T>> parts(static_cast<std::size_t>(team));
#ifdef _OPENMP
#pragma omp parallel num_threads(team) if (team > 1)
#endif
  {
#ifdef _OPENMP
    std::vector<T>& out = parts[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
#else
    std::vector<T>& out = parts[0];
#endif
    for (long i = 0; i < static_cast<long>(n); ++i) visit(static_cast<std::size_t>(i), out);
  }
  std::vector<T> all = std::move(parts[0]);
  for (std::size_t t = 1; t < parts.size(); ++t) all.insert(all.end(), parts[t].begin(), parts[t].end());
  return all;
}

}  // namespace malha::contact_detail
