// A convergence study: each method rendered at rising budgets, its wall time and its error
// against a reference, as a table (Markdown, CSV, JSON) and error-against-time plots (PNG, SVG),
// resumable like `gpm catalog`.
//
// Budget b: pt renders b × ptSpp samples per pixel; pm and gpm store b × photons caustic photons
// (the global map scaled by the same factor) at the scene's spp, or at b × photonSpp; or, in a
// progressive study, b passes (or b seconds of passes) of budget 1's work. Without a
// reference file the reference is a pt render at referenceSpp, cached in the output folder
// (reused while the scene is unchanged).
#pragma once

#include "experiments/report.h"
#include "experiments/table.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gpm {

struct StudyOptions {
    std::string scene;
    std::vector<std::string> methods = {"pt", "pm", "gpm"};
    std::vector<uint32_t> budgets = {1, 2, 4, 8, 16, 32};
    std::string outDir = ".";
    std::string reference;     // reference EXR; "" = a pt render cached in outDir
    uint32_t referenceSpp = 0; // 0: 4 × the largest pt budget's spp
    uint32_t ptSpp = 1;
    uint64_t photons = 0;   // 0: the scene's caustic count / 8
    uint32_t photonSpp = 0; // pm/gpm spp per budget unit; 0: the scene's spp at every budget
    double scale = 1.0;
    std::optional<uint32_t> threads;
    std::vector<std::string> allowPaths;
    bool causticFocus = false; // caustic region: only its largest connected part (one focus)
    // Progressive (docs/progressive.md): one render per method in passes of budget 1's work,
    // read at its pass boundaries, instead of a render per budget. Passes: budget b is the mean
    // of the first b passes; Seconds: budget b is the mean of the passes done within b seconds
    // (the render's own clock, from the start of its scene build).
    enum class Mode { Scaled, Passes, Seconds };
    Mode mode = Mode::Passes;
    std::function<void(const std::string&)> log; // progress lines; may be empty
    const std::atomic<bool>* cancel = nullptr;
};

struct StudyRow {
    std::string method;
    uint32_t budget = 0;
    uint32_t spp = 0;
    uint64_t photons = 0; // caustic photons; 0 for pt
    double seconds = 0, rmse = 0, clampedRmse = 0, relMse = 0, causticRmse = 0;
    std::optional<double> edge; // caustic edge width (px)
    bool skipped = false;       // read back from a complete earlier render
};

struct StudyResult {
    int status = 0;             // 0: done; 1: a render failed; 2: bad input
    std::string error;          // when status is not 0 (scene errors go to the log)
    std::vector<StudyRow> rows; // per method, per budget, in the options' order
    ResultTable table;          // the rows as written to study.md and study.csv
    std::string referenceNote;
    std::optional<size_t> causticRegionPixels;
    std::optional<double> referenceEdge;
    Report report; // study.md and study.json
};

// Renders, measures and writes OUT/study.{md,csv,json}, study_rmse.{png,svg} and, with a caustic
// region, study_caustic_rmse.{png,svg}; progressive modes also write each method's final image as
// OUT/METHOD.{exr,png,stats.*} (and METHOD.samples.png for a +adaptive method).
StudyResult runStudy(const StudyOptions& options);

} // namespace gpm
