// An experiment as data: the runs it renders (a scene file and the overrides applied to it), the
// named measures it takes from the renders, and its page: paragraphs, tables and figures built
// from the measured values, and the findings it expects (claims checked by comparisons of those
// values). experiments/dissertation.cpp holds the dissertation's; experiments/reproduce.h runs
// them. Text fields are templates: `{key}` is a measured value (see expandTemplate).
#pragma once

#include "scenedesc/scene_desc.h"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace gpm {

// The edits a run applies to its scene file's description, as catalog-style overrides.
struct SceneOverrides {
    std::optional<IntegratorKind> integrator;
    bool ptSpp = false; // render.spp from the run's options (reproduce's --pt-spp)
    std::optional<float> validFraction;
    std::optional<uint64_t> causticPhotons, globalPhotons;
    std::optional<float> areaLightSize; // every area light becomes a square of this side
    bool causticAov = false;            // add the caustic layer (measures read it)
    bool withoutPointLights = false;    // remove the point lights

    void apply(SceneDesc& scene, uint32_t ptSppValue) const;
    // "key=value" per override, in a fixed order ("render.integrator=gpm", "lights.point=none").
    std::vector<std::string> describe(uint32_t ptSppValue) const;
};

struct RunSpec {
    std::string id;     // output name: OUT/ID.{exr,png,stats.json}
    std::string scene;  // scene file, relative to the experiments' scene folder
    std::string figure; // the dissertation's figure ("5.10")
    std::string caption;
    SceneOverrides overrides;
};

// A named measure (experiments/measures.h) taken on some runs. What `key`, `target` and
// `reference` mean is up to the measure; `reference` is usually the run whose caustic region
// the others are measured over.
struct MeasureSpec {
    std::string measure;
    std::vector<std::string> runs;
    std::string reference;
    std::string key;
    double target = 0;
};

// lhs against rhs × factor (or factor alone when rhs is ""), or within [low, high] (× rhs).
// beyondErrors: the difference must exceed two combined standard errors.
enum class Relation { Less, Greater, Between };
struct Comparison {
    std::string label; // how the check reads ("GPM's leak below half PM's"); a template
    std::string lhs;
    Relation relation = Relation::Less;
    std::string rhs;
    double factor = 1, low = 0, high = 0;
    bool beyondErrors = false;
};

// The dissertation's claim, checked by comparisons: all hold → holds, some → partly, none →
// does not hold; a value not measured, or a failed precondition, → not measured.
struct ExpectedFinding {
    std::string title, claim, evidence;    // templates
    std::vector<Comparison> preconditions; // for a measurement that means something
    std::vector<Comparison> checks;
    std::vector<Comparison> context; // shown with the checks, not part of the verdict
    std::string whenNot;             // a note when it does not (fully) hold; a template
};

struct TextSpec {
    std::string text; // a template
};
struct ListSpec {
    std::vector<std::string> items; // templates
};
// A table with a row per run: each cell a template where `$run` is the row's run and `$1`, `$2`,
// ... its arguments. Rows of runs that did not render are left out when `renderedOnly`.
struct TableSpec {
    std::vector<std::string> headers;
    std::vector<std::string> cells;
    std::vector<std::pair<std::string, std::vector<std::string>>> rows; // run, arguments
    bool renderedOnly = true;
};
// A grid of the runs' thumbnails (or a plot, by its file stem), headers as templates.
struct FigureSpec {
    std::vector<std::string> headers;
    std::vector<std::vector<std::string>> rows; // run ids, or "plot:STEM"
};
// A line plot of measured series (Measurements::series), written as PNG and SVG.
struct PlotSpec {
    std::string file; // stem in the page's image folder
    std::string title, xLabel, yLabel;
    std::vector<std::pair<std::string, std::string>> series; // series key, legend
};
using PageSpec = std::variant<TextSpec, ListSpec, TableSpec, FigureSpec, PlotSpec, ExpectedFinding>;

struct Experiment {
    std::string id, title;
    std::vector<std::string> runs; // the runs it renders or reads; shown when one rendered
    std::vector<MeasureSpec> measures;
    std::vector<PageSpec> page;
};

// Builders for the tables of experiments (the aggregates' designated initializers would leave
// members out, which -Wextra flags).
MeasureSpec measure(std::string name, std::vector<std::string> runs, std::string reference = "",
                    std::string key = "", double target = 0);
Comparison less(std::string label, std::string lhs, std::string rhs, double factor = 1);
Comparison greater(std::string label, std::string lhs, std::string rhs, double factor = 1);
Comparison below(std::string label, std::string lhs, double value);
Comparison above(std::string label, std::string lhs, double value);
Comparison between(std::string label, std::string lhs, double low, double high);
// lhs < rhs beyond two combined standard errors.
Comparison narrower(std::string label, std::string lhs, std::string rhs);
ExpectedFinding expect(std::string title, std::string claim, std::string evidence,
                       std::vector<Comparison> checks, std::string whenNot = "");

// Runs (in render order) and the experiments that use them (in page order).
struct ExperimentSuite {
    std::string title;
    std::vector<RunSpec> runs;
    std::vector<Experiment> experiments;
    const RunSpec* run(const std::string& id) const;
};

} // namespace gpm
