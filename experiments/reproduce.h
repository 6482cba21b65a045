// Runs an experiment suite: renders its runs (resumable: outputs matching the scene hash are
// reused), takes its measures, evaluates its findings and writes the page as Markdown and JSON
// with small images and plots. `gpm reproduce` runs the dissertation's suite through it.
#pragma once

#include "experiments/experiment.h"
#include "experiments/finding.h"
#include "experiments/measures.h"
#include "experiments/report.h"

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gpm {

struct ReproduceOptions {
    std::string outDir = "out/dissertation";
    std::string results; // page path; default OUT/results.md (the JSON beside it, .json)
    std::string scenes = "scenes/dissertation";
    std::string commit;    // of the binary that rendered, named on the page
    std::string generator; // of the binary writing the page, when it differs (stored renders)
    double scale = 1.0;    // resolution × scale, photon counts × scale²
    uint32_t ptSpp = 64;   // spp of runs with the ptSpp override
    std::optional<uint32_t> threads;
    std::vector<std::string> only;               // render only these run ids (all when empty)
    std::function<void(const std::string&)> log; // progress lines; may be empty
    const std::atomic<bool>* cancel = nullptr;
};

struct ReproduceResult {
    int status = 0;      // 0: done; 1: a render failed (the page is still written); 2: bad input
    std::string error;   // when status is 2
    size_t failures = 0; // runs that failed to render
    RunOutputs runs;     // every run (rendered or not), with its scene as it would render
    Measurements measurements;
    Report report;
    std::string markdownPath, jsonPath, imageDir;
};

ReproduceResult runExperiments(const ExperimentSuite& suite, const ReproduceOptions& options);

// The dissertation's suite, after writing its 32,512-face sphere mesh when missing.
ReproduceResult reproduceDissertation(const ReproduceOptions& options);

} // namespace gpm
