// The report model of an experiment run (`gpm reproduce`, tests, the server): a title, sections
// of paragraphs, lists, tables, figure grids and evaluated findings, written as Markdown for
// people and as JSON for programs. It knows nothing of rendering or measuring.
#pragma once

#include "experiments/table.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace gpm {

// How a measured finding came out against the claim it checks.
enum class Verdict { Holds, Partly, DoesNotHold, NotMeasured };
const char* toString(Verdict v); // "holds", "partly holds", "does not hold", "not measured"

// One comparison of a finding with the values it compared ("GPM's leak 0 < 0.5 × PM's 0.00114").
struct ReportCheck {
    std::string text;
    std::optional<bool> holds; // nothing: a value was not measured
    bool counts = true;        // false: shown as context, not part of the verdict
};

struct ReportFinding {
    std::string title;    // "PM leaks, GPM does not"
    std::string claim;    // the dissertation's claim
    std::string evidence; // the measured values in a sentence or two
    std::vector<ReportCheck> checks;
    Verdict verdict = Verdict::NotMeasured;
    std::string note; // why, when it does not hold or is not measured
};

// An image on the page: a path relative to the page, or none when it was not made.
struct ReportFigure {
    std::string id;      // alt text
    std::string path;    // "" = not rendered
    std::string link;    // an alternative format of the same figure ("results/lod.svg"), or ""
    std::string problem; // why there is no image ("not rendered", "thumbnail failed: ...")
};

struct ReportParagraph {
    std::string text;
};
struct ReportList {
    std::vector<std::string> items;
};
struct ReportFigureGrid {
    std::vector<std::string> headers;            // one per column
    std::vector<std::vector<ReportFigure>> rows; // each padded to headers.size() on output
};
using ReportBlock =
    std::variant<ReportParagraph, ReportList, ResultTable, ReportFigureGrid, ReportFinding>;

struct ReportSection {
    std::string title;
    std::vector<ReportBlock> blocks;
};

struct Report {
    std::string title;
    std::vector<ReportBlock> preamble; // before the first section
    std::vector<ReportSection> sections;

    // Every finding of every section, in page order.
    std::vector<const ReportFinding*> findings() const;
    std::string toMarkdown() const;
    nlohmann::json toJson() const;
};

} // namespace gpm
