// A reader listener that takes every valid sample into a thread-safe queue, with the
// writer that sent it, and counts the matched writers. The application thread pops
// samples; DDS threads only push.
#pragma once

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <optional>

namespace apiary::dds {

// A sample, the GUID of the writer that sent it (its prefix names the participant) and
// when the listener took it.
template <class T>
struct Received {
  T data;
  eprosima::fastrtps::rtps::GUID_t writer;
  std::chrono::steady_clock::time_point at;
};

template <class T>
class SampleQueue : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit SampleQueue(std::size_t capacity = 100000) : capacity_(capacity) {}

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      if (queue_.size() >= capacity_) {
        queue_.pop_front();  // never grow without bound; counted as dropped
        ++dropped_;
      }
      queue_.push_back(Received<T>{std::move(sample),
                                   eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle),
                                   std::chrono::steady_clock::now()});
      cv_.notify_all();
    }
  }
  void on_subscription_matched(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
    matched_ = s.current_count;
  }

  // The next sample, waiting at most `timeout`.
  std::optional<T> Pop(std::chrono::milliseconds timeout) {
    auto r = PopReceived(timeout);
    if (!r) return std::nullopt;
    return std::move(r->data);
  }
  std::optional<T> TryPop() { return Pop(std::chrono::milliseconds(0)); }
  // The same, with the writer that sent the sample.
  std::optional<Received<T>> PopReceived(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [&] { return !queue_.empty(); })) return std::nullopt;
    Received<T> s = std::move(queue_.front());
    queue_.pop_front();
    return s;
  }
  std::optional<Received<T>> TryPopReceived() { return PopReceived(std::chrono::milliseconds(0)); }
  int matched() const { return matched_; }
  long dropped() const { return dropped_; }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Received<T>> queue_;
  std::atomic<int> matched_{0};
  std::atomic<long> dropped_{0};
};

}  // namespace apiary::dds
