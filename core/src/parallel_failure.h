#pragma once

// An exception may not leave an OpenMP parallel region: it would terminate the process (out of
// memory inside a worker thread printed "terminate called after throwing std::bad_alloc" instead
// of the command's message). Each worker runs its body through ParallelFailure::run, which keeps
// the first exception; the caller rethrows it after the region.

#include <exception>
#include <utility>

namespace palpate::detail {

class ParallelFailure {
 public:
  // Runs f(); an exception it throws is kept (the first one only) instead of propagating.
  template <typename F>
  void run(F&& f) noexcept {
    try {
      std::forward<F>(f)();
    } catch (...) {
      keep(std::current_exception());
    }
  }
  // After the region: rethrows the kept exception, if any.
  void rethrow() const {
    if (first_) std::rethrow_exception(first_);
  }

 private:
  void keep(std::exception_ptr e) noexcept {
#pragma omp critical(palpate_parallel_failure)
    if (!first_) first_ = std::move(e);
  }
  std::exception_ptr first_;
};

}  // namespace palpate::detail
