// Patch cache with a memory threshold and least-recently-used cleanup (paper §5; ALGORITHM.md
// §10.1): a cleanup sorts the patches by last access and drops the oldest fraction. The stamps are
// written under the shared lock as relaxed atomics, which is what makes [A]'s scheme race-free.
#include "relax/patch_cache.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "isoremesh/errors.h"

namespace isoremesh::relaxation {

Index CachedPatch::local_face(Index f) const {
  const auto it = std::lower_bound(faces_.begin(), faces_.end(), f);
  return it != faces_.end() && *it == f ? static_cast<Index>(it - faces_.begin()) : kInvalidIndex;
}

void CachedPatch::set_reference_faces(std::vector<Index> faces) {
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  faces_ = std::move(faces);
}

PatchCache::PatchCache(Index num_reference_faces, std::size_t memory_limit_bytes, double evict_fraction)
    : limit_(memory_limit_bytes), evict_fraction_(evict_fraction), by_face_(num_reference_faces) {
  if (!(evict_fraction > 0.0 && evict_fraction <= 1.0))
    throw InvalidOptions(
        fmt::format("patch cache: the eviction fraction must be in (0, 1] (got {})", evict_fraction));
}

void PatchCache::insert(std::shared_ptr<const CachedPatch> patch) {
  if (!patch) return;
  for (Index f : patch->reference_faces())
    if (f >= by_face_.size())
      throw InvalidInput(fmt::format("patch cache: patch covers face {} but the reference mesh has {} faces",
                                     f, by_face_.size()));
  std::unique_lock lock(mutex_);
  insert_locked(std::move(patch));
}

void PatchCache::stage(std::shared_ptr<const CachedPatch> patch, std::uint64_t order) {
  if (!patch) return;
  staged_.store(true, std::memory_order_relaxed);
  const std::lock_guard lock(staging_mutex_);
  staging_.emplace_back(order, std::move(patch));
}

void PatchCache::publish() {
  std::vector<std::pair<std::uint64_t, std::shared_ptr<const CachedPatch>>> staged;
  {
    const std::lock_guard lock(staging_mutex_);
    staged.swap(staging_);
  }
  // Equal keys and faces (one request staged twice) build equal patches: either order will do.
  std::sort(staged.begin(), staged.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return a.second->reference_faces() < b.second->reference_faces();
  });
  std::unique_lock lock(mutex_);
  epoch_.fetch_add(1, std::memory_order_relaxed);
  for (auto& [order, patch] : staged) {
    for (Index f : patch->reference_faces())
      if (f >= by_face_.size())
        throw InvalidInput(fmt::format(
            "patch cache: patch covers face {} but the reference mesh has {} faces", f, by_face_.size()));
    insert_locked(std::move(patch));
  }
}

void PatchCache::insert_locked(std::shared_ptr<const CachedPatch> patch) {
  const std::size_t bytes = charged_bytes(*patch);
  while (patches_ > 0 && bytes_ + bytes > limit_) {
    evict_least_recently_used();
    ++cleanups_;
  }
  std::uint32_t slot = 0;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
  } else {
    slot = static_cast<std::uint32_t>(slots_.size());
    slots_.emplace_back();
  }
  patch->last_access_.store(tick(), std::memory_order_relaxed);
  const auto& faces = patch->reference_faces();
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const Entry entry{patch->face_key(static_cast<Index>(k)), slot, static_cast<Index>(k)};
    auto& entries = by_face_[faces[k]];
    // Before the entries with an equal key: the newest of equals is offered first.
    entries.insert(std::lower_bound(entries.begin(), entries.end(), entry,
                                    [](const Entry& a, const Entry& b) { return a.key < b.key; }),
                   entry);
  }
  slots_[slot] = std::move(patch);
  ++patches_;
  bytes_ += bytes;
  peak_bytes_ = std::max(peak_bytes_, bytes_);
}

void PatchCache::evict_least_recently_used() {
  struct Age {
    std::uint64_t stamp;
    std::uint32_t slot;
  };
  std::vector<Age> ages;
  ages.reserve(patches_);
  for (std::uint32_t s = 0; s < slots_.size(); ++s)
    if (slots_[s]) ages.push_back({slots_[s]->last_access(), s});
  const auto count = static_cast<std::size_t>(std::ceil(evict_fraction_ * static_cast<double>(ages.size())));
  const std::size_t evict = std::clamp<std::size_t>(count, 1, ages.size());
  // Ties (never, with a strictly increasing clock) would be broken by slot, deterministically.
  std::nth_element(ages.begin(), ages.begin() + static_cast<std::ptrdiff_t>(evict - 1), ages.end(),
                   [](const Age& a, const Age& b) {
                     return a.stamp < b.stamp || (a.stamp == b.stamp && a.slot < b.slot);
                   });
  for (std::size_t k = 0; k < evict; ++k) {
    const std::uint32_t s = ages[k].slot;
    for (Index f : slots_[s]->reference_faces()) {
      auto& entries = by_face_[f];
      // Keeps the insertion order of the rest.
      entries.erase(
          std::find_if(entries.begin(), entries.end(), [s](const Entry& e) { return e.slot == s; }));
    }
    bytes_ -= charged_bytes(*slots_[s]);
    slots_[s].reset();  // a reader holding the patch keeps it alive
    free_slots_.push_back(s);
    --patches_;
    ++evictions_;
  }
}

std::size_t PatchCache::charged_bytes(const CachedPatch& patch) {
  return patch.memory_bytes() + patch.reference_faces().size() * sizeof(Entry);
}

PatchCacheStats PatchCache::stats() const {
  std::shared_lock lock(mutex_);
  return {evictions_, cleanups_, patches_, bytes_, peak_bytes_};
}

}  // namespace isoremesh::relaxation
