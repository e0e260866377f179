#ifndef PALLETDOCK_SERVER_IMAGE_MEMORY_BUDGET_H_
#define PALLETDOCK_SERVER_IMAGE_MEMORY_BUDGET_H_

#include <atomic>
#include <cstdint>
#include <memory>

#include "server/metrics_sink.h"

namespace palletdock::server {

// Bytes of decoded Dock stream images, all streams together. An image
// reserves its decoded size before it is decoded (the size is known from
// its header) and gives it back when the last holder (the session's kept
// images, a localization using it) lets go, so the decoded images of every
// stream stay within the budget whatever the trucks send.
//
// With `metrics`, the bytes in use are the gauge palletdock_dock_image_bytes.
class ImageMemoryBudget {
 public:
  explicit ImageMemoryBudget(int64_t capacity_bytes, MetricsSink* metrics = nullptr)
      : capacity_(capacity_bytes), metrics_(metrics) {}

  ImageMemoryBudget(const ImageMemoryBudget&) = delete;
  ImageMemoryBudget& operator=(const ImageMemoryBudget&) = delete;

  // Held while the bytes are in use; releases them when destroyed.
  class Reservation {
   public:
    Reservation(ImageMemoryBudget* budget, int64_t bytes) : budget_(budget), bytes_(bytes) {}
    ~Reservation() { budget_->Add(-bytes_); }
    Reservation(const Reservation&) = delete;
    Reservation& operator=(const Reservation&) = delete;

   private:
    ImageMemoryBudget* budget_;
    int64_t bytes_;
  };

  // `bytes` reserved, or null when they do not fit. The budget must outlive
  // the reservation.
  std::shared_ptr<Reservation> TryReserve(int64_t bytes) {
    int64_t used = used_.load();
    do {
      if (bytes > capacity_ - used) return nullptr;
    } while (!used_.compare_exchange_weak(used, used + bytes));
    Report(bytes);
    return std::make_shared<Reservation>(this, bytes);
  }

  int64_t used() const { return used_.load(); }
  int64_t capacity() const { return capacity_; }

 private:
  void Add(int64_t bytes) {
    used_.fetch_add(bytes);
    Report(bytes);
  }
  void Report(int64_t bytes) {
    if (metrics_ != nullptr)
      metrics_->AddToGauge("palletdock_dock_image_bytes", {}, static_cast<double>(bytes));
  }

  const int64_t capacity_;
  MetricsSink* const metrics_;
  std::atomic<int64_t> used_{0};
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_IMAGE_MEMORY_BUDGET_H_
