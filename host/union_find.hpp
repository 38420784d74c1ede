// Disjoint sets over 0..n-1 (union by size, path halving: near-constant time per operation).
// The one union-find of the program: node copies in topology (SPEC 1), bodies for the contact
// plan (SPEC 4), merged gas chambers (SPEC 7) and fragments (SPEC 8). Which element becomes a
// set's root is an implementation detail: callers that number sets do so by first appearance in
// an order of their own, so their numbering does not depend on it.
#pragma once

#include <cstddef>
#include <numeric>
#include <utility>
#include <vector>

namespace fdemcl {

class UnionFind {
public:
  explicit UnionFind(std::size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }

  std::size_t size() const { return parent_.size(); }

  // The root of i's set.
  int find(int i) {
    while (parent_[i] != i)
      i = parent_[i] = parent_[parent_[i]];
    return i;
  }

  // Joins the sets of a and b; false when they were one set already.
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }

  bool same(int a, int b) { return find(a) == find(b); }

private:
  std::vector<int> parent_, size_;
};

} // namespace fdemcl
