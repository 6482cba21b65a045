// Measured values of an experiment run, the templates its page text is written in, and the
// evaluation of its expected findings against those values.
#pragma once

#include "experiments/experiment.h"
#include "experiments/plot.h"
#include "experiments/report.h"

#include <cmath>
#include <map>
#include <string>

namespace gpm {

struct Measured {
    double value = NAN;
    double stdError = 0; // 0 when the measure gives none
};

// Values are keyed "measure.run[.part]" ("leak.rooms_pm_leak", "edge_radial.sphere_pm.box");
// texts hold words and run ids a measure picked (texts["near30"] = "sphere_gpm_30"); a key's
// "@name" part stands for texts["name"].
struct Measurements {
    std::map<std::string, Measured> values;
    std::map<std::string, std::string> texts;
    std::map<std::string, PlotSeries> series;

    void set(const std::string& key, double value, double stdError = 0);
    // "@name" parts replaced by texts["name"].
    std::string resolve(const std::string& key) const;
    // The finite value under the (resolved) key, or nothing.
    std::optional<Measured> find(const std::string& key) const;
};

// Text with `{key}` replaced by the key's text, or its value: whole numbers as integers, others
// with 3 significant digits (`{key:N}` N digits, `{key%}` × 100, `{key±}` with its standard
// error); "-" when neither is there. `$run` and `$1`, `$2`, ... are replaced first by `run` and
// `args`.
std::string expandTemplate(const std::string& text, const Measurements& m,
                           const std::string& run = "", const std::vector<std::string>& args = {});

// The number text `{key}` gives (whole numbers as integers, else `digits` significant digits).
std::string valueText(double v, int digits = 3);

// One comparison evaluated: its text with the numbers it compared, and whether it holds.
ReportCheck evaluate(const Comparison& c, const Measurements& m);
ReportFinding evaluate(const ExpectedFinding& f, const Measurements& m);

} // namespace gpm
