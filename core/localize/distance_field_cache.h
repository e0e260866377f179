#ifndef PALLETDOCK_CORE_LOCALIZE_DISTANCE_FIELD_CACHE_H_
#define PALLETDOCK_CORE_LOCALIZE_DISTANCE_FIELD_CACHE_H_

#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "core/localize/model_distance_field.h"
#include "core/model/pallet_model.h"

namespace palletdock {

// Distance fields of the models localizations ran on, kept for the next
// request on the same model (a build takes milliseconds for a pallet, far
// longer for a large client model), within a budget in bytes: beyond it the
// least recently used fields are dropped. A server that meets a new client
// model with every call (differing only in name) so keeps at most the
// budget, not one field per model ever sent.
//
// Builds run outside the cache's lock, so a long build holds up no other
// localization (two callers of one new model may both build it; the
// second's copy is dropped). A field larger than the budget is built and
// used but not kept.
class DistanceFieldCache {
 public:
  explicit DistanceFieldCache(size_t capacity_bytes);

  // The process's cache, which Localizer uses (64 MiB unless set).
  static DistanceFieldCache& Shared();

  // Evicts down to the new budget at once; 0 keeps nothing.
  void SetCapacity(size_t bytes);

  // The field of `model` at `resolution` and `margin`, cached or built
  // asking `cancelled` (may be null) between grid rows; null when cancelled.
  std::shared_ptr<const ModelDistanceField> Get(const PalletModel& model, double resolution,
                                                double margin,
                                                const std::function<bool()>& cancelled);

  // Whether Get would find the field without building it (a server
  // schedules a call that must build a large one as expensive work).
  bool Contains(const PalletModel& model, double resolution, double margin) const;

  size_t bytes() const;
  size_t entries() const;
  size_t capacity() const;

 private:
  struct Entry {
    std::string key;
    std::shared_ptr<const ModelDistanceField> field;
  };
  void EvictLocked();

  mutable std::mutex mutex_;
  size_t capacity_;
  size_t bytes_ = 0;
  std::list<Entry> entries_;  // most recently used first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_DISTANCE_FIELD_CACHE_H_
