// The version string baked in at build time.
#include "core/version.h"

namespace gpm {
const char* gpmVersion() { return GPM_VERSION; }
} // namespace gpm
