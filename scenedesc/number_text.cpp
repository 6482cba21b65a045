// Shortest round-tripping number text, for the printer and for transforms kept as written.
#include "scenedesc/number_text.h"

#include <cstdio>
#include <cstdlib>

namespace gpm::detail {

std::string fmtNum(double v) {
    char buf[64];
    for (int p = 15; p <= 17; ++p) {
        std::snprintf(buf, sizeof buf, "%.*g", p, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string fmtNum(float v) {
    char buf[64];
    for (int p = 6; p <= 9; ++p) {
        std::snprintf(buf, sizeof buf, "%.*g", p, double(v));
        if (std::strtof(buf, nullptr) == v) break;
    }
    return buf;
}

} // namespace gpm::detail
