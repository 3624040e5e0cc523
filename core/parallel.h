// A small parallel loop for independent items (profile files, arc fits): the calling thread and
// up to max_threads - 1 others take the items in turn; where no thread can be started the
// calling thread does every item. Returns what each item threw (null where nothing), for the
// caller to raise in its own order (RethrowFirst: the first item's).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace spherecal {

template <typename F>
std::vector<std::exception_ptr> ParallelFor(size_t n, size_t max_threads, const F& f) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t i = next++; i < n; i = next++) {
      try {
        f(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const size_t threads = std::min(
      {max_threads, static_cast<size_t>(std::max(1u, std::thread::hardware_concurrency())), n});
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // No more threads: the others and this one share the items.
    }
  }
  work();
  for (std::thread& t : pool) t.join();
  return errors;
}

inline void RethrowFirst(const std::vector<std::exception_ptr>& errors) {
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace spherecal
