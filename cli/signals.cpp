// SIGINT as a cancel flag; SIGINT and SIGTERM waited for on a thread.
#include "cli/signals.h"

#include <pthread.h>

#include <thread>
#include <utility>

namespace gpm::cli {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void onInterrupt(int) {
    g_interrupted.store(true);
}

} // namespace

InterruptFlag::InterruptFlag() {
    g_interrupted = false;
    m_previous = std::signal(SIGINT, onInterrupt);
}

InterruptFlag::~InterruptFlag() {
    std::signal(SIGINT, m_previous);
}

const std::atomic<bool>* InterruptFlag::flag() const {
    return &g_interrupted;
}

sigset_t blockStopSignals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    return set;
}

void onStopSignal(const sigset_t& set, std::function<void(int)> stop) {
    std::thread([set, stop = std::move(stop)] {
        int sig = 0;
        sigwait(&set, &sig);
        stop(sig);
    }).detach();
}

} // namespace gpm::cli
