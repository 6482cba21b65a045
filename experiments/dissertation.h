// The dissertation's chapter 5 and 6 experiments (scenes/dissertation/) as data: their runs,
// measures, pages and expected findings. `gpm reproduce` runs them (experiments/reproduce.h).
#pragma once

#include "experiments/experiment.h"

namespace gpm {

ExperimentSuite dissertationSuite();

// Parts of the suite defined in dissertation_gems.cpp (the brilliant's, the corner's, table 5.1).
std::vector<Experiment> gemExperiments(); // the round brilliant (5.9-5.11), other cuts (5.12-5.14)
Experiment cornerExperiment();
Experiment table51Experiment();

} // namespace gpm
