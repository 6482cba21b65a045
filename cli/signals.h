// Signals for the commands: Ctrl-C stops a render or a batch cleanly (InterruptFlag); the server
// and the worker stop on SIGINT or SIGTERM, handed to one waiting thread.
#pragma once

#include <atomic>
#include <csignal>
#include <functional>

namespace gpm::cli {

// While it lives, SIGINT sets flag() (false at the start) instead of ending the process; the
// previous handler is restored at the end. One at a time.
class InterruptFlag {
public:
    InterruptFlag();
    ~InterruptFlag();
    InterruptFlag(const InterruptFlag&) = delete;
    InterruptFlag& operator=(const InterruptFlag&) = delete;
    const std::atomic<bool>* flag() const;

private:
    void (*m_previous)(int);
};

// Blocks SIGINT and SIGTERM in this thread and so in every thread it starts afterwards (call it
// before starting any); onStopSignal then hands the first of them to `stop` on a thread of its own.
sigset_t blockStopSignals();
void onStopSignal(const sigset_t& set, std::function<void(int)> stop);

} // namespace gpm::cli
