#include "engine/progressive/pass_schedule.h"

#include <algorithm>
#include <numeric>

namespace gpm {

const char* toString(StopReason r) {
    switch (r) {
    case StopReason::Passes:
        return "passes";
    case StopReason::TimeLimit:
        return "time_limit";
    case StopReason::TargetError:
        return "target_error";
    case StopReason::Canceled:
        return "canceled";
    case StopReason::None:
    default:
        return "none";
    }
}

void PassSchedule::passDone(double start, double end, double relativeError) {
    m_durations.push_back(std::max(0.0, end - start));
    m_lastError = relativeError;
}

double PassSchedule::predictedPassSeconds() const {
    if (m_durations.empty()) return 0;
    const double mean =
        std::accumulate(m_durations.begin(), m_durations.end(), 0.0) / double(m_durations.size());
    // Passes that grow longer (gpm's carried beams) are predicted by the latest one.
    return std::max(mean, m_durations.back());
}

bool PassSchedule::startNext(double now) {
    if (m_durations.empty()) return true; // always one pass
    if (m_durations.size() >= m_budget.passes) {
        m_reason = StopReason::Passes;
        return false;
    }
    if (m_budget.targetError > 0 && m_lastError >= 0 && m_lastError <= m_budget.targetError) {
        m_reason = StopReason::TargetError;
        return false;
    }
    if (m_budget.timeLimit > 0 && now + predictedPassSeconds() > m_budget.timeLimit) {
        m_reason = StopReason::TimeLimit;
        return false;
    }
    return true;
}

} // namespace gpm
