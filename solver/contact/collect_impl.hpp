#pragma once
// Self-contact's loops over pairs and elements on the kernels' threads (solver/parallel.hpp),
// with results that do not depend on the thread count. Internal: included by the contact
// sources only, which are built with OpenMP where the build has it.
#include <cstddef>
#include <exception>
#include <vector>

#include "malha/solver/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace malha::contact_detail {

// Fewer pairs than this are tested on one thread (a thread's start costs more than the work).
constexpr std::size_t kMinParallelPairs = 4096;

// visit(i, out) for i in [0, n) on the kernels' threads: thread t of T takes the block
// [n t / T, n (t + 1) / T) and appends to a list of its own, and the lists are joined in thread
// order, so the result is the serial one, element for element, whatever the thread count. An
// exception in a block (no memory for a list) is rethrown after the threads have joined: one
// escaping a parallel region would end the program.
template <class T, class Visit>
std::vector<T> collect(std::size_t n, Visit&& visit) {
  const int team = n >= kMinParallelPairs ? threads() : 1;
  std::vector<std::vector<T>> parts(static_cast<std::size_t>(team));
  std::vector<std::exception_ptr> failed(static_cast<std::size_t>(team));
#ifdef _OPENMP
#pragma omp parallel num_threads(team) if (team > 1)
#endif
  {
#ifdef _OPENMP
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), count = static_cast<std::size_t>(omp_get_num_threads());
#else
    const std::size_t t = 0, count = 1;
#endif
    try {
      for (std::size_t i = n * t / count; i < n * (t + 1) / count; ++i) visit(i, parts[t]);
    } catch (...) {
      failed[t] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  std::vector<T> all = std::move(parts[0]);
  for (std::size_t t = 1; t < parts.size(); ++t) all.insert(all.end(), parts[t].begin(), parts[t].end());
  return all;
}

}  // namespace malha::contact_detail
