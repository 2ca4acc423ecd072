// Independent items shared out over the cores.
//
// ParallelFor(n, work) calls work(i, worker) once for every i in [0, n) on
// up to `workers` threads, the calling thread among them (worker 0), and
// returns when every call has returned. worker in [0, workers) names the
// thread, for per-thread state (a detector each). Items are handed out one
// at a time from an atomic counter, so uneven items balance; which thread
// takes which item is not fixed, so work must write only to item i's place
// (results in item order are then the same as a serial loop's). Threads are
// started per call (tens of microseconds): for items of a millisecond or a
// few hundred of a microsecond, not finer.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace dltsync {

// The cores to use: all of them, at most 4 (beyond that the memory and the
// serial parts dominate what this project parallelises).
inline unsigned DefaultWorkers() { return std::clamp(std::thread::hardware_concurrency(), 1u, 4u); }

template <typename Work>
void ParallelFor(size_t n, Work&& work, unsigned workers = DefaultWorkers()) {
  std::atomic<size_t> next{0};
  const auto run = [&](unsigned worker) {
    for (size_t i = next++; i < n; i = next++) work(i, worker);
  };
  std::vector<std::thread> pool;
  for (unsigned w = 1; w < workers && w < n; ++w) pool.emplace_back(run, w);
  run(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace dltsync
