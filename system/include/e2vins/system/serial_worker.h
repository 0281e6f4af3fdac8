// Runs jobs one at a time in the order they were submitted: on a background
// thread, or inline in submit() when built without one. Both give the same
// results for the same jobs; the thread only lets the caller work meanwhile.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace e2vins {

class SerialWorker {
 public:
  explicit SerialWorker(bool background);
  // Runs what is still queued, then joins.
  ~SerialWorker();
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  void submit(std::function<void()> job);
  // Blocks until at most max_unfinished submitted jobs have not finished.
  // Rethrows (once) the first exception a job threw; later jobs still run.
  void waitUntilUnfinished(uint64_t max_unfinished);
  void waitIdle() { waitUntilUnfinished(0); }
  bool background() const { return thread_.joinable(); }

 private:
  void run();
  void rethrowFailure();

  std::mutex mutex_;
  std::condition_variable job_ready_, job_done_;
  std::deque<std::function<void()>> queue_;
  uint64_t submitted_ = 0, finished_ = 0;
  bool stopping_ = false;
  std::exception_ptr failure_;
  std::thread thread_;
};

}  // namespace e2vins
