// Hashing and ordering of photon intersection histories.
#include "engine/grouping/history.h"

#include <algorithm>

namespace gpm {

namespace {
inline uint64_t splitmixFinalise(uint64_t x) { // splitmix64 finaliser: full avalanche
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    x ^= x >> 31;
    return x;
}
} // namespace

uint64_t hashHistory(std::span<const uint32_t> h) {
    uint64_t acc = 0x9e3779b97f4a7c15ull ^ (uint64_t(h.size()) * 0xc2b2ae3d27d4eb4full);
    size_t i = 0;
    // Two words per round: the pair is mixed before it is folded in, so word order matters.
    for (; i + 1 < h.size(); i += 2) {
        uint64_t w = (uint64_t(h[i]) << 32) | h[i + 1];
        acc = (acc ^ splitmixFinalise(w + 0x165667b19e3779f9ull)) * 0x9fb21c651e98df25ull;
        acc ^= acc >> 29;
    }
    if (i < h.size()) {
        acc = (acc ^ splitmixFinalise(uint64_t(h[i]) + 0x27d4eb2f165667c5ull)) *
              0x9fb21c651e98df25ull;
        acc ^= acc >> 29;
    }
    return splitmixFinalise(acc);
}

bool historyLess(std::span<const uint32_t> a, std::span<const uint32_t> b) {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end());
}

} // namespace gpm
