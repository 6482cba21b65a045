// The version string baked in at build time (the project version from CMake).
#pragma once

namespace gpm {
const char* gpmVersion();
} // namespace gpm
