// The named measures experiments take from their renders (MeasureSpec::measure), each writing
// values keyed "NAME.RUN" into Measurements. The table is explicit: measureNames() lists it.
#pragma once

#include "experiments/batch.h"
#include "experiments/experiment.h"
#include "experiments/finding.h"

#include <map>
#include <string>
#include <vector>

namespace gpm {

// One run as rendered (or read back from a complete earlier render).
struct RunOutput {
    const RunSpec* spec = nullptr;
    SceneDesc desc; // as rendered: overrides and scale applied
    BatchResult result;
};
using RunOutputs = std::map<std::string, RunOutput>;

// The run when it rendered, else null.
const RunOutput* rendered(const RunOutputs& runs, const std::string& id);

// Takes the measure on the spec's runs (those that rendered); false for an unknown measure.
bool takeMeasure(const MeasureSpec& spec, const RunOutputs& runs, Measurements& out);
std::vector<std::string> measureNames();

} // namespace gpm
