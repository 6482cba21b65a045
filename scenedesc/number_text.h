// Canonical number text: the shortest %g form that reads back to the same value.
#pragma once

#include <string>

namespace gpm::detail {

std::string fmtNum(double v);
std::string fmtNum(float v);

} // namespace gpm::detail
