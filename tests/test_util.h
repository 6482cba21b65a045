// Helpers every test area shares: temp folders (temp_dir.h), polling with a bound, reading a
// file, counting occurrences, and whether the suite runs under the sanitizers.
#pragma once

#include "tests/temp_dir.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace gpm::test {

// Polls pred() every 20 ms until it holds or `seconds` pass (a bound that only catches a hang);
// returns pred().
template <class F> bool waitUntil(F pred, double seconds = 20) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        if (pred()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return pred();
}

inline std::string readAll(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream os;
    os << f.rdbuf();
    return os.str();
}

// Non-overlapping occurrences of `what` in `text`.
inline int countOf(const std::string& text, const std::string& what) {
    if (what.empty()) return 0;
    int n = 0;
    for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size()))
        ++n;
    return n;
}

// Sanitizer builds (GPM_SANITIZED=1, scripts/test.sh) render several times slower: tests use
// smaller scenes there and keep the same shape.
inline bool sanitized() {
    const char* v = std::getenv("GPM_SANITIZED");
    return v && std::string(v) == "1";
}

} // namespace gpm::test
