// Log-log interpolation on the lower envelopes of measured error curves.
#include "experiments/curves.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gpm {

namespace {
bool valid(double t, double e) {
    return t > 0 && e > 0 && std::isfinite(t) && std::isfinite(e);
}

double lerpLog(double x, double x0, double x1, double y0, double y1) {
    double u = (std::log(x) - std::log(x0)) / (std::log(x1) - std::log(x0));
    return std::exp(std::log(y0) + u * (std::log(y1) - std::log(y0)));
}

// log(a) − log(b) of the envelopes at each shared sample time of their overlap.
std::vector<std::pair<double, double>> logDifferences(const ErrorCurve& a, const ErrorCurve& b) {
    ErrorCurve ea = lowerEnvelope(a), eb = lowerEnvelope(b);
    std::vector<double> ts = ea.time;
    ts.insert(ts.end(), eb.time.begin(), eb.time.end());
    std::sort(ts.begin(), ts.end());
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    std::vector<std::pair<double, double>> out;
    for (double t : ts) {
        auto va = errorAt(ea, t), vb = errorAt(eb, t);
        if (va && vb) out.push_back({t, std::log(*va) - std::log(*vb)});
    }
    return out;
}
} // namespace

ErrorCurve lowerEnvelope(const ErrorCurve& c) {
    std::vector<std::pair<double, double>> pts;
    for (size_t i = 0; i < std::min(c.time.size(), c.error.size()); ++i)
        if (valid(c.time[i], c.error[i])) pts.push_back({c.time[i], c.error[i]});
    std::sort(pts.begin(), pts.end());
    ErrorCurve out;
    for (auto [t, e] : pts) {
        if (!out.error.empty()) e = std::min(e, out.error.back());
        if (!out.time.empty() && out.time.back() == t) {
            out.error.back() = e;
            continue;
        }
        out.time.push_back(t);
        out.error.push_back(e);
    }
    return out;
}

std::optional<double> timeToReach(const ErrorCurve& curve, double target, double tolerance) {
    ErrorCurve c = lowerEnvelope(curve);
    const double goal = target * (1 + tolerance);
    for (size_t i = 0; i < c.time.size(); ++i) {
        if (c.error[i] > goal) continue;
        if (i == 0) return c.time[0];
        return lerpLog(goal, c.error[i - 1], c.error[i], c.time[i - 1], c.time[i]);
    }
    return std::nullopt;
}

std::optional<double> errorAt(const ErrorCurve& curve, double t) {
    ErrorCurve c = lowerEnvelope(curve);
    if (c.time.empty() || t < c.time.front() || t > c.time.back()) return std::nullopt;
    for (size_t i = 0; i + 1 < c.time.size(); ++i)
        if (t <= c.time[i + 1])
            return lerpLog(t, c.time[i], c.time[i + 1], c.error[i], c.error[i + 1]);
    return c.error.back();
}

std::vector<Crossover> crossovers(const ErrorCurve& a, const ErrorCurve& b) {
    std::vector<Crossover> out;
    std::optional<double> prevT, prevD;
    for (auto [t, d] : logDifferences(a, b)) {
        if (prevD && ((*prevD > 0 && d <= 0) || (*prevD < 0 && d >= 0))) {
            // Linear in log t between the two sample times.
            double u = *prevD / (*prevD - d);
            double tc = std::exp(std::log(*prevT) + u * (std::log(t) - std::log(*prevT)));
            out.push_back({tc, *prevD > 0});
        }
        if (d != 0) {
            prevT = t;
            prevD = d;
        }
    }
    return out;
}

std::optional<bool> betterThroughout(const ErrorCurve& a, const ErrorCurve& b) {
    bool below = false, above = false;
    for (auto [t, d] : logDifferences(a, b)) {
        below = below || d < 0;
        above = above || d > 0;
    }
    if (below == above) return std::nullopt;
    return below;
}

} // namespace gpm
