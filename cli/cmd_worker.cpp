// `gpm worker --store postgresql://... [--workers N] [--lease S] [--heartbeat S]`: a render host on
// a shared job store. It claims jobs, renders them, writes logs and outputs into the store and
// renews its leases; SIGINT/SIGTERM stop it (renders in flight are queued again).
#include "cli/commands.h"
#include "cli/signals.h"
#include "core/image_file.h"
#include "jobs/backend.h"
#include "jobs/job_queue.h"
#include "jobs/job_store.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>
#include <unistd.h>

namespace gpm::cli {
namespace {

struct WorkerArgs {
    std::string storeUrl;
    std::string dataDir;
    jobs::QueueOptions queue;
    double idleExit = 0; // seconds with nothing queued or running before exiting; 0 = never
};

int runWorker(WorkerArgs a) {
    if (a.storeUrl.empty())
        if (const char* env = std::getenv("GPM_STORE")) a.storeUrl = env;
    if (!jobs::isPostgresUrl(a.storeUrl)) {
        std::fprintf(stderr, "gpm worker: error: --store must be a postgresql:// URL (a SQLite "
                             "store belongs to its one `gpm serve`)\n");
        return 2;
    }
    bool ownScratch = a.dataDir.empty();
    if (ownScratch)
        a.dataDir =
            (std::filesystem::temp_directory_path() / ("gpm-worker-" + std::to_string(::getpid())))
                .string();
    const sigset_t stopSignals = blockStopSignals();

    std::unique_ptr<jobs::JobStore> store;
    std::unique_ptr<jobs::JobQueue> queue;
    try {
        // As `gpm serve`: OpenImageIO loads before the first job, and a missing plugin is an
        // error here.
        spdlog::info("gpm worker: image plugin {}", imagePluginPath());
        store = jobs::openJobStore(a.storeUrl, a.dataDir);
        queue = std::make_unique<jobs::JobQueue>(*store, jobs::engineBackend(), a.queue);
        queue->start();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gpm worker: error: %s\n", e.what());
        return 1;
    }
    const jobs::QueueOptions& o = queue->options();
    const std::string threads =
        o.threads > 0 ? std::to_string(o.threads) + " thread(s)" : "all cores";
    std::printf("gpm worker: %s rendering from %s (%d render(s) at once, %s each, lease %g s, "
                "heartbeat %g s)\n",
                o.owner.c_str(), store->describe().c_str(), o.workers, threads.c_str(),
                o.leaseSeconds, o.heartbeatSeconds);
    std::fflush(stdout);

    std::atomic<bool> stop{false};
    onStopSignal(stopSignals, [&stop](int sig) {
        spdlog::info("gpm worker: signal {}, stopping (running jobs are queued again)", sig);
        stop = true;
    });
    auto idleSince = std::chrono::steady_clock::now();
    while (!stop) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        if (a.idleExit <= 0) continue;
        auto now = std::chrono::steady_clock::now();
        bool busy = queue->metrics().running > 0;
        if (!busy) {
            try {
                auto counts = store->countByState();
                busy = counts[jobs::JobState::Queued] > 0;
            } catch (const std::exception&) {
                busy = true; // the store is away: not a reason to leave
            }
        }
        if (busy) idleSince = now;
        if (std::chrono::duration<double>(now - idleSince).count() >= a.idleExit) {
            spdlog::info("gpm worker: idle for {} s, exiting", a.idleExit);
            break;
        }
    }
    queue->stop();
    auto m = queue->metrics();
    std::printf("gpm worker: stopped; %lld succeeded, %lld failed, %lld canceled, %lld lease(s) "
                "lost\n",
                (long long)m.rendersSucceeded, (long long)m.rendersFailed,
                (long long)m.rendersCanceled, (long long)m.leasesLost);
    std::fflush(stdout);
    if (ownScratch) {
        std::error_code ec;
        std::filesystem::remove_all(a.dataDir, ec);
    }
    return 0;
}

} // namespace

void addWorkerCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<WorkerArgs>();
    auto& q = args->queue;
    q.timeLimitSeconds = 3600;
    auto* cmd = app.add_subcommand(
        "worker", "Render jobs from a shared PostgreSQL job store (see docs/deploy.md)");
    cmd->add_option("--store", args->storeUrl,
                    "postgresql://user@host:port/db of the server (default $GPM_STORE)");
    cmd->add_option("--data", args->dataDir,
                    "Local scratch folder for inputs and outputs (default a temporary folder)");
    cmd->add_option("--workers", q.workers, "Concurrent renders on this host")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    cmd->add_option("--threads", q.threads,
                    "Threads each render or shard of passes is given (default: all cores)")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--lease", q.leaseSeconds,
                    "Seconds a claimed job stays ours without a heartbeat; a dead worker's job is "
                    "taken over after this")
        ->capture_default_str()
        ->check(CLI::Range(0.5, 86400.0));
    cmd->add_option("--heartbeat", q.heartbeatSeconds,
                    "Seconds between lease renewals (well under --lease)")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 3600.0));
    cmd->add_option("--max-attempts", q.maxAttempts,
                    "Runs a job may start before a job whose workers keep dying is failed")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    cmd->add_option("--time-limit", q.timeLimitSeconds,
                    "Seconds a job may render when it sets no time_limit")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--name", q.owner, "Lease owner name in logs (default host:pid)");
    cmd->add_option("--idle-exit", args->idleExit,
                    "Exit after this many seconds with nothing queued (batch schedulers); 0 = "
                    "never")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    cmd->callback([args, &exitCode] { exitCode = runWorker(*args); });
}

} // namespace gpm::cli
