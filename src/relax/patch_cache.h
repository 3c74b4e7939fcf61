// The patch cache of the paper (§5 "Optimizations", after [SG03]; ALGORITHM.md §10.1, §13):
// parametrised patches are kept until a memory threshold is crossed, then the 20% least recently
// used are evicted. Lookups by reference face under a shared lock, inserts and evictions under an
// exclusive one; patches are immutable and shared, access stamps are relaxed atomics.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <span>
#include <utility>
#include <vector>

#include "isoremesh/mesh.h"

namespace isoremesh::relaxation {

//! What the cache needs of a patch: the reference faces it covers (sorted, distinct) and the
//! memory it holds. Immutable once inserted, except for the access stamp the cache keeps in it.
class CachedPatch {
 public:
  CachedPatch() = default;
  CachedPatch(const CachedPatch&) = delete;
  CachedPatch& operator=(const CachedPatch&) = delete;
  virtual ~CachedPatch() = default;

  //! Reference faces of the patch, ascending and distinct.
  [[nodiscard]] const std::vector<Index>& reference_faces() const { return faces_; }
  //! Position of reference face f in reference_faces(), or kInvalidIndex if f is not covered.
  [[nodiscard]] Index local_face(Index f) const;
  [[nodiscard]] bool covers(Index f) const { return local_face(f) != kInvalidIndex; }
  //! The order in which the cache offers patches for a face: lowest key first (e.g. how far the
  //! face lies from the patch's centre). 0 unless set.
  [[nodiscard]] float face_key(Index local) const { return keys_.empty() ? 0.0F : keys_[local]; }
  //! Bytes charged to the cache for this patch (its arrays; the cache adds its index entries).
  [[nodiscard]] std::size_t memory_bytes() const { return bytes_; }
  //! The cache clock at the last lookup that returned this patch (or at its insertion).
  [[nodiscard]] std::uint64_t last_access() const { return last_access_.load(std::memory_order_relaxed); }

 protected:
  //! Sets the covered faces (sorted and deduplicated here).
  void set_reference_faces(std::vector<Index> faces);
  void set_memory_bytes(std::size_t bytes) { bytes_ = bytes; }
  //! One key per reference face, in the order of reference_faces().
  void set_face_keys(std::vector<float> keys) { keys_ = std::move(keys); }

 private:
  friend class PatchCache;
  std::vector<Index> faces_;
  std::vector<float> keys_;
  std::size_t bytes_ = 0;
  mutable std::atomic<std::uint64_t> last_access_{0};
};

struct PatchCacheStats {
  std::size_t evictions = 0;   //!< patches evicted so far
  std::size_t cleanups = 0;    //!< times the memory threshold triggered an eviction round
  std::size_t patches = 0;     //!< patches held now
  std::size_t bytes = 0;       //!< memory held now (patches and their index entries)
  std::size_t peak_bytes = 0;  //!< largest memory held after any insertion
};

//! A thread-safe cache of immutable patches indexed by reference face. find() may run
//! concurrently with itself and with insert(); a patch returned by find() stays valid for as long
//! as the caller holds it, even if it is evicted meanwhile.
class PatchCache {
 public:
  //! `memory_limit_bytes`: threshold that triggers a cleanup; `evict_fraction` of the patches
  //! (rounded up) with the oldest access are removed per cleanup (the paper: 20%).
  PatchCache(Index num_reference_faces, std::size_t memory_limit_bytes, double evict_fraction = 0.2);

  //! Where a candidate patch covers a group of faces: the local face of the first face of the
  //! group it covers, and that face's position in the group.
  struct GroupHit {
    Index local = kInvalidIndex;
    std::size_t member = 0;
  };
  static constexpr std::size_t kMaxGroups = 4;

  //! Among the patches that cover `face` and at least one face of each of `groups` (at most
  //! kMaxGroups; found by intersecting the per-face patch lists, as [A] does), the first for
  //! which accept(patch, local, hits) holds, where local == patch.local_face(face) and hits[g]
  //! tells where group g is covered; candidates come in ascending order of the patches'
  //! face_key(local) (ties: the most recently inserted first). Returns null if none is accepted.
  //! Marks the returned patch as just used. accept runs under the shared lock: it must not call
  //! back into the cache.
  template <class Accept>
  std::shared_ptr<const CachedPatch> find(Index face, std::span<const std::span<const Index>> groups,
                                          const Accept& accept) const {
    std::shared_lock lock(mutex_);
    if (face >= by_face_.size() || groups.size() > kMaxGroups) return nullptr;
    std::array<GroupHit, kMaxGroups> hits{};
    for (const Entry& entry : by_face_[face]) {
      const std::shared_ptr<const CachedPatch>& patch = slots_[entry.slot];
      bool covered = true;
      for (std::size_t g = 0; g < groups.size() && covered; ++g) {
        hits[g] = GroupHit{};
        // The patch's own face list (a bisection), not the other patches on the group's faces.
        for (std::size_t m = 0; m < groups[g].size() && hits[g].local == kInvalidIndex; ++m) {
          const Index local = patch->local_face(groups[g][m]);
          if (local != kInvalidIndex) hits[g] = GroupHit{local, m};
        }
        covered = hits[g].local != kInvalidIndex;
      }
      if (!covered) continue;
      if (!accept(*patch, entry.local, std::span<const GroupHit>(hits.data(), groups.size()))) continue;
      patch->last_access_.store(tick(), std::memory_order_relaxed);
      return patch;
    }
    return nullptr;
  }

  //! find() without groups: accept(patch, local).
  template <class Accept>
  std::shared_ptr<const CachedPatch> find(Index face, const Accept& accept) const {
    return find(face, {}, [&](const CachedPatch& patch, Index local, std::span<const GroupHit>) {
      return accept(patch, local);
    });
  }

  //! Inserts a patch. If the held memory plus the new patch would exceed the limit, rounds of
  //! eviction run first until it fits or the cache is empty, so the memory held never exceeds
  //! max(limit, size of one patch).
  void insert(std::shared_ptr<const CachedPatch> patch);

  //! Staged insertion, for results that must not depend on the order of concurrent calls: a
  //! staged patch stays invisible to find() until publish(), which inserts all staged patches in
  //! ascending `order` (ties: by their faces), so the cache's content, slots and evictions depend
  //! only on what was staged, not on which thread staged it first. From the first stage() on, the
  //! access stamps are the publication count, the same for every lookup between two publish()
  //! calls (eviction ties go by slot).
  void stage(std::shared_ptr<const CachedPatch> patch, std::uint64_t order);
  //! Inserts the staged patches (see stage()); call when no find() or stage() runs.
  void publish();

  [[nodiscard]] PatchCacheStats stats() const;
  //! What a patch counts against the limit: its memory_bytes() plus the cache's index entries.
  [[nodiscard]] static std::size_t charged_bytes(const CachedPatch& patch);
  [[nodiscard]] std::size_t memory_limit_bytes() const { return limit_; }

 private:
  struct Entry {
    float key;           // the patch's face_key for this face: the lookup order
    std::uint32_t slot;  // the patch
    Index local;         // the face's position in the patch's reference_faces()
  };
  std::uint64_t tick() const {
    return staged_.load(std::memory_order_relaxed) ? epoch_.load(std::memory_order_relaxed)
                                                   : clock_.fetch_add(1, std::memory_order_relaxed) + 1;
  }
  void insert_locked(std::shared_ptr<const CachedPatch> patch);  // exclusive lock held
  void evict_least_recently_used();                              // exclusive lock held

  std::size_t limit_;
  double evict_fraction_;
  mutable std::shared_mutex mutex_;
  mutable std::atomic<std::uint64_t> clock_{0};
  // Staging: patches waiting for publish() with their order keys, under their own mutex.
  std::atomic<bool> staged_{false};
  std::atomic<std::uint64_t> epoch_{0};
  std::mutex staging_mutex_;
  std::vector<std::pair<std::uint64_t, std::shared_ptr<const CachedPatch>>> staging_;
  // Guarded by mutex_: slots (null when free), free slot ids, per-face lists of slot ids in
  // insertion order, and the accounting.
  std::vector<std::shared_ptr<const CachedPatch>> slots_;
  std::vector<std::uint32_t> free_slots_;
  std::vector<std::vector<Entry>> by_face_;
  std::size_t patches_ = 0;
  std::size_t bytes_ = 0;
  std::size_t peak_bytes_ = 0;
  std::size_t evictions_ = 0;
  std::size_t cleanups_ = 0;
};

}  // namespace isoremesh::relaxation
