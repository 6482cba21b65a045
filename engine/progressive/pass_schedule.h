// When a progressive render stops: after `passes` passes, when the next pass is predicted to end
// past the time limit, when the estimated relative error reaches the target, or on cancel. A
// pass is started only when the measured pass times predict it ends inside the limit (the mean
// pass time so far, or the last pass's if longer: the first pass's warm-up only makes it more
// careful, and passes that grow are caught); there is always at least one pass. Pure logic on
// given times, so tests drive it with a fake clock.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gpm {

enum class StopReason { None, Passes, TimeLimit, TargetError, Canceled };
const char* toString(StopReason r); // "passes", "time_limit", "target_error", "canceled"

struct PassBudget {
    uint32_t passes = 1;    // at most this many passes (>= 1)
    double timeLimit = 0;   // seconds from the render's start; 0 = none
    double targetError = 0; // estimated relative RMSE to stop at; 0 = none
};

class PassSchedule {
public:
    explicit PassSchedule(const PassBudget& budget) : m_budget(budget) {}
    // Record a finished pass: its start and end (seconds since the render began) and the
    // estimated relative error after it (negative: not known yet).
    void passDone(double start, double end, double relativeError);
    // Whether to start another pass at time `now`; when not, reason() says why.
    bool startNext(double now);
    StopReason reason() const { return m_reason; }
    uint32_t passesDone() const { return uint32_t(m_durations.size()); }
    // The predicted length of the next pass: max(mean, last) of those done (0 before the first).
    double predictedPassSeconds() const;
    const PassBudget& budget() const { return m_budget; }

private:
    PassBudget m_budget;
    std::vector<double> m_durations;
    double m_lastError = -1;
    StopReason m_reason = StopReason::None;
};

} // namespace gpm
