// Whether the faces at one vertex fall into several fans: the bowtie test that the preprocessing
// (pipeline/preprocess.cpp) makes for every vertex, on the few faces a vertex has. (The mesh checks,
// core/validation.cpp, join the corners over their edge groups instead.)
#pragma once

#include <meshzipper/types.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <utility>

namespace meshzipper {

/// The most faces has_several_fans_small takes; a vertex with more goes to a sort-based grouping.
inline constexpr Index kSmallFanFaces = 32;

/// Whether the n <= kSmallFanFaces faces at a vertex fall into more than one fan, two faces being
/// in one fan when they share an edge at the vertex: keys_of(i) gives the two edges of local face i
/// that meet at the vertex, as keys that name an edge (the edge's other vertex, or its edge group),
/// the one the face leaves the vertex by first.
///
/// Most vertices are one consistently oriented fan, and a walk around it tells so: face i is
/// followed by a face whose first key is i's second (the edge after i, turning the way the faces
/// do). When the walks forward and backward from face 0 reach every face, all share edges with
/// each other: one fan. Otherwise (a bowtie, a face turned the other way, an edge with three faces)
/// a union-find on small local arrays, each key matched by a linear search over the keys seen so
/// far (a vertex has a handful of faces) instead of a sort.
template <class KeysOf>
bool has_several_fans_small(Index n, KeysOf&& keys_of) {
    static_assert(kSmallFanFaces <= 32, "the walk's faces are bits of a 32-bit mask");
    Index leave[kSmallFanFaces], arrive[kSmallFanFaces];
    for (Index i = 0; i < n; ++i) std::tie(leave[i], arrive[i]) = keys_of(i);
    const std::uint32_t all = n == 32 ? ~std::uint32_t{0} : (std::uint32_t{1} << n) - 1;
    std::uint32_t reached = 1;
    for (Index at = 0;;) {  // forward: the face leaving by the edge `at` arrives by
        Index next = 0;
        while (next < n && leave[next] != arrive[at]) ++next;
        if (next == n || (reached >> next & 1)) break;
        reached |= std::uint32_t{1} << next;
        at = next;
    }
    for (Index at = 0; reached != all;) {  // backward
        Index before = 0;
        while (before < n && arrive[before] != leave[at]) ++before;
        if (before == n || (reached >> before & 1)) break;
        reached |= std::uint32_t{1} << before;
        at = before;
    }
    if (reached == all) return false;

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
        join(leave[i], i);
        join(arrive[i], i);
    }
    return fans > 1;
}

}  // namespace meshzipper
