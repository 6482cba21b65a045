// Error-against-time curves of a convergence study: when a method first reaches an error, and
// when one method's curve crosses another's (log-log interpolation between measured points).
#pragma once

#include <optional>
#include <vector>

namespace gpm {

struct ErrorCurve {
    std::vector<double> time;  // seconds, in any order
    std::vector<double> error; // the error at each time
};

// The best error reached by each time: the valid points sorted by time, each error replaced by
// the running minimum, one point per distinct time. Under machine load a larger budget can be
// timed faster than a smaller one, so measured times need not rise with budget.
ErrorCurve lowerEnvelope(const ErrorCurve& c);

// Relative slack on a target error: a method whose best error is within 0.5% of the target
// counts as reaching it, so near-ties of measured errors do not read as "never".
inline constexpr double kReachTolerance = 0.005;

// The earliest time at which the lower envelope is at or below target·(1 + tolerance),
// interpolating log error against log time between the bracketing points. Nothing if it never
// gets there.
std::optional<double> timeToReach(const ErrorCurve& c, double target,
                                  double tolerance = kReachTolerance);

// Log-log linear interpolation of the lower envelope's error at time t; nothing outside its
// time range.
std::optional<double> errorAt(const ErrorCurve& c, double t);

// Times in the overlap of the two envelopes' time ranges where a − b changes sign (a overtakes b
// when it goes from above to below), found on the union of both envelopes' sample times.
struct Crossover {
    double time;
    bool aBecomesBetter; // a's error drops below b's at `time`
};
std::vector<Crossover> crossovers(const ErrorCurve& a, const ErrorCurve& b);

// Without a crossover: which envelope is lower at every shared sample time of the overlap (ties
// aside). True: a is better throughout; false: b is; nothing when they cross, tie everywhere or
// do not overlap.
std::optional<bool> betterThroughout(const ErrorCurve& a, const ErrorCurve& b);

} // namespace gpm
