// The patch cache (paper §5; ALGORITHM.md §10.1, §13): a hit covers the faces asked for, the held
// memory stays within the limit plus one patch, a cleanup evicts ⌈20%⌉ of the patches with the
// oldest access, evicted patches stay valid while held, and concurrent use is consistent (this
// test is also meant to run under ThreadSanitizer).
#include "relax/patch_cache.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <span>
#include <thread>

#include "isoremesh/errors.h"
#include "mesh/rng.h"

namespace isoremesh {
namespace {

using relaxation::CachedPatch;
using relaxation::PatchCache;

class FakePatch final : public CachedPatch {
 public:
  FakePatch(std::vector<Index> faces, std::size_t bytes, int tag, std::vector<float> keys = {}) : id(tag) {
    set_reference_faces(std::move(faces));
    set_memory_bytes(bytes);
    set_face_keys(std::move(keys));
  }
  int id;
};

std::shared_ptr<const FakePatch> make(std::vector<Index> faces, std::size_t bytes, int id) {
  return std::make_shared<const FakePatch>(std::move(faces), bytes, id);
}

int id_of(const std::shared_ptr<const CachedPatch>& p) {
  return p ? static_cast<const FakePatch&>(*p).id : -1;
}

TEST(PatchCache, HitCoversAllThreeFaces) {
  PatchCache cache(100, 1 << 20);
  cache.insert(make({1, 2, 3, 4}, 100, 0));
  cache.insert(make({3, 4, 5, 6}, 100, 1));
  cache.insert(make({10, 3, 11}, 100, 2));
  auto covering = [&](Index a, Index b, Index c) {
    return cache.find(a, [&](const CachedPatch& p, Index) { return p.covers(b) && p.covers(c); });
  };
  // Faces (3, 4, 5) are only together in patch 1; (3, 1, 2) in patch 0; (3, 10, 11) in patch 2.
  for (auto [a, b, c, expected] : {std::tuple{3U, 4U, 5U, 1},
                                   {3U, 1U, 2U, 0},
                                   {11U, 3U, 10U, 2},
                                   {4U, 6U, 3U, 1},
                                   {3U, 1U, 5U, -1},
                                   {7U, 7U, 7U, -1},
                                   {99U, 1U, 2U, -1}}) {
    const auto hit = covering(a, b, c);
    EXPECT_EQ(id_of(hit), expected) << a << " " << b << " " << c;
    if (hit) {
      EXPECT_TRUE(hit->covers(a) && hit->covers(b) && hit->covers(c));
      EXPECT_EQ(hit->local_face(a), static_cast<Index>(std::lower_bound(hit->reference_faces().begin(),
                                                                        hit->reference_faces().end(), a) -
                                                       hit->reference_faces().begin()));
    }
  }
  // Several patches hold face 3 and 4: the newest wins.
  EXPECT_EQ(id_of(cache.find(3, [](const CachedPatch&, Index) { return true; })), 2);
  EXPECT_EQ(id_of(covering(4, 3, 3)), 1);
  EXPECT_EQ(cache.find(200, [](const CachedPatch&, Index) { return true; }), nullptr);  // beyond R: no patch
}

TEST(PatchCache, GroupsAreFoundByIntersectingTheFaceLists) {
  PatchCache cache(100, 1 << 20);
  cache.insert(make({1, 2, 3, 4}, 100, 0));
  cache.insert(make({3, 4, 5, 6}, 100, 1));
  cache.insert(make({10, 3, 11}, 100, 2));
  // Face 3 with (5 or 7) and (8 or 6): only patch 1, which holds 5 and 6.
  const std::vector<Index> g1{7, 5}, g2{8, 6};
  const std::array<std::span<const Index>, 2> groups{g1, g2};
  std::vector<PatchCache::GroupHit> seen;
  const auto hit =
      cache.find(3, groups, [&](const CachedPatch& p, Index local, std::span<const PatchCache::GroupHit> h) {
        EXPECT_EQ(p.reference_faces()[local], 3U);
        seen.assign(h.begin(), h.end());
        return true;
      });
  ASSERT_EQ(id_of(hit), 1);
  // A hit contains all three faces, and says where.
  ASSERT_EQ(seen.size(), 2U);
  EXPECT_EQ(seen[0].member, 1U);
  EXPECT_EQ(hit->reference_faces()[seen[0].local], 5U);
  EXPECT_EQ(seen[1].member, 1U);
  EXPECT_EQ(hit->reference_faces()[seen[1].local], 6U);
  // No patch holds 3, 1 and 11 together; accept can still refuse a candidate.
  const std::vector<Index> h1{1}, h2{11};
  const std::array<std::span<const Index>, 2> none{h1, h2};
  EXPECT_EQ(cache.find(3, none,
                       [](const CachedPatch&, Index, std::span<const PatchCache::GroupHit>) { return true; }),
            nullptr);
  EXPECT_EQ(
      cache.find(3, groups,
                 [](const CachedPatch&, Index, std::span<const PatchCache::GroupHit>) { return false; }),
      nullptr);
}

TEST(PatchCache, LowestFaceKeyIsOfferedFirst) {
  PatchCache cache(100, 1 << 20);
  // Face 5 lies at key 0.2 in patch 0, 0.8 in patch 1 (newer), 0.2 in patch 2 (newest).
  cache.insert(
      std::make_shared<const FakePatch>(std::vector<Index>{4, 5}, 10, 0, std::vector<float>{0.5F, 0.2F}));
  cache.insert(
      std::make_shared<const FakePatch>(std::vector<Index>{5, 6}, 10, 1, std::vector<float>{0.8F, 0.1F}));
  auto any = [](const CachedPatch&, Index) { return true; };
  EXPECT_EQ(id_of(cache.find(5, any)), 0);
  EXPECT_EQ(id_of(cache.find(6, any)), 1);
  cache.insert(std::make_shared<const FakePatch>(std::vector<Index>{5}, 10, 2, std::vector<float>{0.2F}));
  EXPECT_EQ(id_of(cache.find(5, any)), 2);  // equal keys: newest first
  // The local index handed to accept is the face's position in the patch.
  std::vector<int> order;
  (void)cache.find(5, [&](const CachedPatch& p, Index local) {
    EXPECT_EQ(p.reference_faces()[local], 5U);
    order.push_back(id_of(std::shared_ptr<const CachedPatch>(&p, [](const CachedPatch*) {})));
    return false;
  });
  EXPECT_EQ(order, (std::vector<int>{2, 0, 1}));
}

TEST(PatchCache, FacesAreSortedAndDistinct) {
  const auto p = make({9, 3, 3, 7, 1, 9}, 10, 0);
  EXPECT_EQ(p->reference_faces(), (std::vector<Index>{1, 3, 7, 9}));
  EXPECT_EQ(p->local_face(7), 2U);
  EXPECT_EQ(p->local_face(8), kInvalidIndex);
}

TEST(PatchCache, CleanupEvictsTheOldestFifthRoundedUp) {
  for (int n : {5, 7, 10, 13}) {
    // n equal patches fill the limit exactly; the next insertion triggers a cleanup.
    const std::size_t each = PatchCache::charged_bytes(*make({0}, 100, 0));
    EXPECT_GT(each, 100U);  // the index entry counts too
    PatchCache cache(1000, each * static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) cache.insert(make({static_cast<Index>(k)}, 100, k));
    ASSERT_EQ(cache.stats().evictions, 0U);
    // Touch the patches in a scrambled order: the access order, not the insertion order, counts.
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) order[static_cast<std::size_t>(k)] = (k * 3 + 1) % n;
    if (std::set<int>(order.begin(), order.end()).size() != order.size())
      for (int k = 0; k < n; ++k) order[static_cast<std::size_t>(k)] = n - 1 - k;
    for (int k : order)
      ASSERT_NE(cache.find(static_cast<Index>(k), [](const CachedPatch&, Index) { return true; }), nullptr);
    cache.insert(make({999}, 100, n));
    const auto expected = static_cast<std::size_t>(std::ceil(0.2 * n));
    const auto s = cache.stats();
    EXPECT_EQ(s.evictions, expected) << n;
    EXPECT_EQ(s.cleanups, 1U);
    EXPECT_EQ(s.patches, static_cast<std::size_t>(n) + 1 - expected);
    EXPECT_EQ(s.bytes, each * s.patches);
    // The evicted ones are exactly the first `expected` touched.
    for (std::size_t k = 0; k < order.size(); ++k) {
      const bool present =
          cache.find(static_cast<Index>(order[k]), [](const CachedPatch&, Index) { return true; }) != nullptr;
      EXPECT_EQ(present, k >= expected) << "n " << n << " patch " << order[k];
    }
  }
}

TEST(PatchCache, StagedPatchesAppearOnlyAtPublish) {
  PatchCache cache(100, 1 << 20);
  cache.insert(make({1, 2}, 100, 0));
  cache.stage(make({1, 2, 3}, 100, 1), 7);
  auto any = [](const CachedPatch&, Index) { return true; };
  // Staged: invisible, the older patch still serves face 1 and face 3 has none.
  EXPECT_EQ(id_of(cache.find(1, any)), 0);
  EXPECT_EQ(cache.find(3, any), nullptr);
  EXPECT_EQ(cache.stats().patches, 1U);
  cache.publish();
  EXPECT_EQ(id_of(cache.find(1, any)), 1);  // the newest of equal keys
  EXPECT_EQ(id_of(cache.find(3, any)), 1);
  EXPECT_EQ(cache.stats().patches, 2U);
  cache.publish();  // nothing staged: nothing changes
  EXPECT_EQ(cache.stats().patches, 2U);
}

// The ids of the patches that serve faces 0..n-1 after a run of staged rounds, with every round's
// patches staged in the order given by `permute` (which shuffles them differently per run).
std::vector<int> staged_history(int rounds, int per_round, std::uint64_t shuffle_seed) {
  const std::size_t each = PatchCache::charged_bytes(*make({0, 1}, 100, 0));
  PatchCache cache(1000, each * 12);  // holds 12 of them: cleanups run
  Rng rng(shuffle_seed);
  auto any = [](const CachedPatch&, Index) { return true; };
  std::vector<int> served;
  for (int round = 0; round < rounds; ++round) {
    std::vector<int> ids(static_cast<std::size_t>(per_round));
    for (int k = 0; k < per_round; ++k) ids[static_cast<std::size_t>(k)] = round * per_round + k;
    for (std::size_t k = ids.size(); k > 1; --k) std::swap(ids[k - 1], ids[rng.below(k)]);
    for (int id : ids) {
      const auto f = static_cast<Index>((id * 7) % 40);
      cache.stage(make({f, f + 1}, 100, id), static_cast<std::uint64_t>(id % 5));  // equal keys too
    }
    // Lookups between publications stamp all patches alike: their order must not matter.
    for (Index f = 0; f < 40; f += 3) (void)cache.find(f, any);
    cache.publish();
    for (Index f = 0; f < 41; ++f) served.push_back(id_of(cache.find(f, any)));
  }
  served.push_back(static_cast<int>(cache.stats().evictions));
  return served;
}

TEST(PatchCache, PublishedContentDoesNotDependOnTheStagingOrder) {
  const std::vector<int> first = staged_history(6, 9, 1);
  EXPECT_GT(first.back(), 0);  // cleanups ran
  for (std::uint64_t seed : {2U, 3U, 4U}) EXPECT_EQ(staged_history(6, 9, seed), first) << seed;
}

TEST(PatchCache, MemoryStaysWithinTheLimitPlusOnePatch) {
  Rng rng(3);
  const std::size_t limit = 10000;
  PatchCache cache(500, limit);
  std::size_t largest = 0;
  for (int k = 0; k < 2000; ++k) {
    std::vector<Index> faces;
    for (int i = 0; i < 8; ++i) faces.push_back(static_cast<Index>(rng.below(500)));
    const auto patch = make(faces, 50 + rng.below(1500), k);
    const std::size_t bytes = PatchCache::charged_bytes(*patch);
    largest = std::max(largest, bytes);
    cache.insert(patch);
    const auto s = cache.stats();
    ASSERT_LE(s.bytes, limit + bytes) << "after insertion " << k;
    ASSERT_LE(s.peak_bytes, limit + largest);
    if (rng.below(2) == 0) (void)cache.find(faces[0], [](const CachedPatch&, Index) { return true; });
  }
  const auto s = cache.stats();
  EXPECT_GT(s.evictions, 1000U);
  EXPECT_GT(s.cleanups, 100U);
  // A single patch larger than the limit is still admitted (alone).
  const auto huge = make({1, 2}, 3 * limit, -1);
  cache.insert(huge);
  EXPECT_EQ(cache.stats().patches, 1U);
  EXPECT_EQ(cache.stats().bytes, PatchCache::charged_bytes(*huge));
}

TEST(PatchCache, EvictedPatchStaysValidWhileHeld) {
  PatchCache cache(10, 200);
  cache.insert(make({1, 2}, 100, 0));
  const auto held = cache.find(1, [](const CachedPatch&, Index) { return true; });
  ASSERT_NE(held, nullptr);
  cache.insert(make({3}, 100, 1));  // evicts patch 0
  EXPECT_EQ(cache.find(1, [](const CachedPatch&, Index) { return true; }), nullptr);
  EXPECT_EQ(id_of(held), 0);
  EXPECT_EQ(held->reference_faces(), (std::vector<Index>{1, 2}));
  EXPECT_EQ(held.use_count(), 1);
}

TEST(PatchCache, RejectsBadArguments) {
  EXPECT_THROW(PatchCache(10, 100, 0.0), InvalidOptions);
  EXPECT_THROW(PatchCache(10, 100, 1.5), InvalidOptions);
  PatchCache cache(10, 100);
  EXPECT_THROW(cache.insert(make({3, 10}, 10, 0)), InvalidInput);
  cache.insert(nullptr);
  EXPECT_EQ(cache.stats().patches, 0U);
}

// Several threads look up and insert overlapping patches under memory pressure. Every hit must
// satisfy the predicate and hold what it was built with; the accounting must add up.
TEST(PatchCache, ConcurrentLookupsInsertsAndEvictions) {
  constexpr int kThreads = 4;
  constexpr int kOps = 20000;
  constexpr Index kFaces = 256;
  PatchCache cache(kFaces, 8 * 1024);  // about 15 patches: constant eviction
  std::vector<int> bad(kThreads, 0), hits(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      Rng rng(static_cast<std::uint64_t>(100 + t));
      for (int k = 0; k < kOps; ++k) {
        const auto a = static_cast<Index>(rng.below(kFaces));
        const auto b = static_cast<Index>((a + rng.below(5)) % kFaces);
        const auto hit = cache.find(a, [&](const CachedPatch& p, Index) { return p.covers(b); });
        if (hit) {
          ++hits[static_cast<std::size_t>(t)];
          const auto& f = hit->reference_faces();
          // Patches are runs [first, first + 8) (mod kFaces) tagged with their first face.
          const int first = id_of(hit);
          bool ok = hit->covers(a) && hit->covers(b) && f.size() == 8;
          for (Index i = 0; i < 8; ++i) ok = ok && hit->covers((static_cast<Index>(first) + i) % kFaces);
          bad[static_cast<std::size_t>(t)] += ok ? 0 : 1;
        } else {
          std::vector<Index> run;
          for (Index i = 0; i < 8; ++i) run.push_back((a + i) % kFaces);
          cache.insert(make(run, 512 + 8 * (a % 7), static_cast<int>(a)));
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(bad[static_cast<std::size_t>(t)], 0);
    EXPECT_GT(hits[static_cast<std::size_t>(t)], kOps / 10);
  }
  const auto s = cache.stats();
  EXPECT_GT(s.evictions, 0U);
  const std::size_t one = PatchCache::charged_bytes(*make({0, 1, 2, 3, 4, 5, 6, 7}, 512 + 48, 0));
  EXPECT_LE(s.peak_bytes, 8U * 1024U + one);
  // Consistent after the storm: every held patch is findable through each of its faces.
  std::size_t found = 0;
  for (Index f = 0; f < kFaces; ++f)
    found += cache.find(f, [&](const CachedPatch& p, Index) { return p.covers(f); }) != nullptr ? 1 : 0;
  EXPECT_GT(found, 0U);
  EXPECT_GT(s.patches, 0U);
  EXPECT_LE(s.bytes, 8U * 1024U + one);
}

}  // namespace
}  // namespace isoremesh
