#include "e2vins/system/serial_worker.h"

#include <utility>

namespace e2vins {

SerialWorker::SerialWorker(bool background) {
  if (background) thread_ = std::thread([this] { run(); });
}

SerialWorker::~SerialWorker() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  job_ready_.notify_one();
  thread_.join();
}

void SerialWorker::submit(std::function<void()> job) {
  if (!thread_.joinable()) {
    ++submitted_;
    try {
      job();
    } catch (...) {
      if (!failure_) failure_ = std::current_exception();
    }
    ++finished_;
    rethrowFailure();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(std::move(job));
    ++submitted_;
  }
  job_ready_.notify_one();
}

void SerialWorker::waitUntilUnfinished(uint64_t max_unfinished) {
  std::unique_lock<std::mutex> lock(mutex_);
  job_done_.wait(lock, [&] { return submitted_ - finished_ <= max_unfinished; });
  lock.unlock();
  rethrowFailure();
}

void SerialWorker::rethrowFailure() {
  std::exception_ptr failure;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::swap(failure, failure_);
  }
  if (failure) std::rethrow_exception(failure);
}

void SerialWorker::run() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      job_ready_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    std::exception_ptr failure;
    try {
      job();
    } catch (...) {
      failure = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (failure && !failure_) failure_ = failure;
      ++finished_;
    }
    job_done_.notify_all();
  }
}

}  // namespace e2vins
