// Internal to the mesh stage: grouping the sides of faces by their undirected edge.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace isoremesh {

//! The records that `generate(emit)` passes to `emit`, sorted stably by key_of(record) =
//! (low << 32) | high, the key of an undirected edge (low <= high < num_vertices): a counting
//! sort by the low vertex, then each bucket by the high vertex, by insertion (a bucket holds
//! about six records for bounded valences) or with std::stable_sort where a vertex of high
//! valence makes it long. Records with equal keys keep the order of generation. `generate` runs
//! twice (counting, then placing), so that only the sorted array is held in memory.
//! O(n + num_vertices) for bounded valences, unlike a comparison sort of all.
template <class Record, class Generate, class KeyOf>
std::vector<Record> sorted_edge_records(std::size_t num_vertices, const Generate& generate,
                                        const KeyOf& key_of) {
  auto low = [&](const Record& r) { return static_cast<std::size_t>(key_of(r) >> 32U); };
  std::vector<std::size_t> start(num_vertices + 1, 0);
  generate([&](const Record& r) { ++start[low(r) + 1]; });
  for (std::size_t v = 0; v < num_vertices; ++v) start[v + 1] += start[v];
  std::vector<Record> sorted(start[num_vertices]);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    generate([&](const Record& r) { sorted[fill[low(r)]++] = r; });
  }
  auto by_key = [&](const Record& x, const Record& y) { return key_of(x) < key_of(y); };
  for (std::size_t v = 0; v < num_vertices; ++v) {
    const auto first = sorted.begin() + static_cast<std::ptrdiff_t>(start[v]);
    const auto last = sorted.begin() + static_cast<std::ptrdiff_t>(start[v + 1]);
    if (last - first > 32) {
      std::stable_sort(first, last, by_key);
      continue;
    }
    for (auto i = first; i != last; ++i)
      for (auto j = i; j != first && by_key(*j, *(j - 1)); --j) std::iter_swap(j, j - 1);
  }
  return sorted;
}

}  // namespace isoremesh
