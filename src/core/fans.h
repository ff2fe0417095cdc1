// Whether the faces at one vertex fall into several fans: the bowtie test that the mesh checks
// (core/validation.cpp) and the preprocessing (pipeline/preprocess.cpp) both make for every vertex,
// on the few faces a vertex has.
#pragma once

#include <meshzipper/types.h>

#include <algorithm>
#include <cstddef>
#include <utility>

namespace meshzipper {

/// The most faces has_several_fans_small takes; a vertex with more goes to a sort-based grouping.
inline constexpr Index kSmallFanFaces = 32;

/// Whether the n <= kSmallFanFaces faces at a vertex fall into more than one fan, two faces being
/// in one fan when they share an edge at the vertex: keys_of(i) gives the two edges of local face i
/// that meet at the vertex, as keys that name an edge (the edge's other vertex, or its edge group).
/// A union-find on small local arrays, each key matched by a linear search over the keys seen so
/// far (a vertex has a handful of faces) instead of a sort.
template <class KeysOf>
bool has_several_fans_small(Index n, KeysOf&& keys_of) {
    Index root[kSmallFanFaces];
    // The keys seen so far and the first local face with each; one slot more for the search's
    // sentinel.
    Index key[2 * kSmallFanFaces + 1], first_with[2 * kSmallFanFaces];
    std::size_t seen = 0;
    Index fans = n;
    const auto find = [&](Index x) {
        while (root[x] != x) x = root[x] = root[root[x]];
        return x;
    };
    const auto join = [&](Index k, Index i) {
        key[seen] = k;
        std::size_t at = 0;
        while (key[at] != k) ++at;
        if (at == seen) {
            first_with[seen++] = i;
            return;
        }
        const Index a = find(i), b = find(first_with[at]);
        if (a != b) {
            root[std::max(a, b)] = std::min(a, b);
            --fans;
        }
    };
    for (Index i = 0; i < n; ++i) {
        root[i] = i;
        const std::pair<Index, Index> keys = keys_of(i);
        join(keys.first, i);
        join(keys.second, i);
    }
    return fans > 1;
}

}  // namespace meshzipper
