#include "core/localize/distance_field_cache.h"

#include <cstdio>

namespace palletdock {
namespace {

// The geometry of the model and grid, not its name: models that differ only
// in name share one field.
std::string Key(const PalletModel& model, double resolution, double margin) {
  std::string key;
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), "%.6f,%.6f", resolution, margin);
  key += buffer;
  for (const PalletBlock& b : model.blocks()) {
    std::snprintf(buffer, sizeof(buffer), "|%.6f,%.6f,%.6f,%.6f", b.x, b.y, b.depth, b.width);
    key += buffer;
  }
  return key;
}

}  // namespace

DistanceFieldCache::DistanceFieldCache(size_t capacity_bytes) : capacity_(capacity_bytes) {}

DistanceFieldCache& DistanceFieldCache::Shared() {
  static DistanceFieldCache* const cache = new DistanceFieldCache(64u << 20);
  return *cache;
}

void DistanceFieldCache::SetCapacity(size_t bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  capacity_ = bytes;
  EvictLocked();
}

std::shared_ptr<const ModelDistanceField> DistanceFieldCache::Get(
    const PalletModel& model, double resolution, double margin,
    const std::function<bool()>& cancelled) {
  const std::string key = Key(model, resolution, margin);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = index_.find(key);
    if (it != index_.end()) {
      entries_.splice(entries_.begin(), entries_, it->second);
      return it->second->field;
    }
  }
  std::shared_ptr<const ModelDistanceField> field =
      ModelDistanceField::Build(model, resolution, margin, cancelled);
  if (!field) return nullptr;
  std::lock_guard<std::mutex> lock(mutex_);
  if (index_.count(key) != 0 || field->bytes() > capacity_) return field;
  entries_.push_front({key, field});
  index_[key] = entries_.begin();
  bytes_ += field->bytes();
  EvictLocked();
  return field;
}

void DistanceFieldCache::EvictLocked() {
  while (bytes_ > capacity_ && !entries_.empty()) {
    bytes_ -= entries_.back().field->bytes();
    index_.erase(entries_.back().key);
    entries_.pop_back();
  }
}

bool DistanceFieldCache::Contains(const PalletModel& model, double resolution,
                                  double margin) const {
  const std::string key = Key(model, resolution, margin);
  std::lock_guard<std::mutex> lock(mutex_);
  return index_.count(key) != 0;
}

size_t DistanceFieldCache::bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bytes_;
}

size_t DistanceFieldCache::entries() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

size_t DistanceFieldCache::capacity() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return capacity_;
}

}  // namespace palletdock
