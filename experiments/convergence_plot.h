// A progressive render's error against time, drawn from its stats' "convergence" table (one row
// per pass): DIR/NAME.error.svg and DIR/NAME.error.png next to the image. The curve is the
// estimated noise (the standard error of the mean image over passes), not the bias.
#pragma once

#include "core/stats.h"

#include <string>

namespace gpm {

// Writes both files when the table has at least two passes with an estimated error; returns
// whether it wrote them. Throws std::runtime_error when a file cannot be written.
bool writeConvergencePlot(const RenderStats& stats, const std::string& dir,
                          const std::string& name);

} // namespace gpm
