// Internal to the metrics stage: disjoint sets with path halving and union by size, plus a
// variant that tracks the parity of each element relative to its root (for orientability).
#pragma once

#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

namespace isoremesh::metrics {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }

  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }

  //! Returns false if a and b were already in one set.
  bool unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }

 private:
  std::vector<std::size_t> parent_;
  std::vector<std::size_t> size_;
};

//! Elements carry a bit; unite(a, b, odd) records bit(a) xor bit(b) == odd and reports a
//! contradiction with what is already known. Used to 2-colour faces into "keep" and "flip".
class ParityUnionFind {
 public:
  explicit ParityUnionFind(std::size_t n) : parent_(n), parity_(n, 0), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }

  //! Root of x and the parity of x relative to it.
  std::pair<std::size_t, std::uint8_t> find(std::size_t x) {
    // Two passes: find the root and the parity, then compress the path.
    std::size_t root = x;
    std::uint8_t parity = 0;
    while (parent_[root] != root) {
      parity ^= parity_[root];
      root = parent_[root];
    }
    std::uint8_t remaining = parity;
    while (parent_[x] != x) {
      const std::size_t next = parent_[x];
      const std::uint8_t step = parity_[x];
      parent_[x] = root;
      parity_[x] = remaining;
      remaining ^= step;
      x = next;
    }
    return {root, parity};
  }

  //! Returns false on a contradiction (the relation closes an odd cycle).
  bool unite(std::size_t a, std::size_t b, bool odd) {
    auto [ra, pa] = find(a);
    auto [rb, pb] = find(b);
    const std::uint8_t want = odd ? 1 : 0;
    if (ra == rb) return (pa ^ pb) == want;
    if (size_[ra] < size_[rb]) {
      std::swap(ra, rb);
      std::swap(pa, pb);
    }
    parent_[rb] = ra;
    parity_[rb] = static_cast<std::uint8_t>(pa ^ pb ^ want);
    size_[ra] += size_[rb];
    return true;
  }

 private:
  std::vector<std::size_t> parent_;
  std::vector<std::uint8_t> parity_;
  std::vector<std::size_t> size_;
};

}  // namespace isoremesh::metrics
