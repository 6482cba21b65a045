// `gpm serve --data DIR [--store URL] [--host H] [--port P] [--workers N] [--token T] [limits...]`:
// the HTTP job server on a SQLite store in DIR, or on a shared PostgreSQL store (--workers 0: no
// local renders, `gpm worker` hosts render); SIGINT/SIGTERM stop it gracefully.
#include "cli/commands.h"
#include "cli/signals.h"
#include "core/image_file.h"
#include "jobs/backend.h"
#include "jobs/job_store.h"
#include "server/api_server.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <unistd.h>

namespace gpm::cli {
namespace {

struct ServeArgs {
    server::ServerOptions options;
    double maxBodyMb = 64;
    double maxMemoryMb = 4096;
};

int serve(ServeArgs a) {
    auto& o = a.options;
    if (o.storeUrl.empty())
        if (const char* env = std::getenv("GPM_STORE")) o.storeUrl = env;
    if (o.dataDir.empty()) {
        if (!jobs::isPostgresUrl(o.storeUrl)) {
            std::fprintf(stderr,
                         "gpm serve: error: --data DIR is required with the SQLite store\n");
            return 2;
        }
        // A shared store keeps everything in the database; the folder is scratch space only.
        o.dataDir =
            (std::filesystem::temp_directory_path() / ("gpm-serve-" + std::to_string(::getpid())))
                .string();
    }
    if (o.token.empty())
        if (const char* env = std::getenv("GPM_TOKEN")) o.token = env;
    o.limits.maxBodyBytes = uint64_t(a.maxBodyMb * 1024 * 1024);
    o.limits.maxMemoryBytes = uint64_t(a.maxMemoryMb * 1024 * 1024);
    if (o.queue.timeLimitSeconds <= 0 || o.queue.timeLimitSeconds > o.limits.maxTimeLimit)
        o.queue.timeLimitSeconds = o.limits.maxTimeLimit;
    if (o.token.empty() && !server::isLoopbackHost(o.host)) {
        std::fprintf(stderr,
                     "gpm serve: error: refusing to listen on %s without a token; pass --token "
                     "(or set GPM_TOKEN), or keep --host 127.0.0.1\n",
                     o.host.c_str());
        return 2;
    }
    // Before the server's threads start: one thread waits for the stop signals and stops it.
    const sigset_t stopSignals = blockStopSignals();
    std::unique_ptr<server::ApiServer> srv;
    try {
        // Jobs write images: OpenImageIO loads now, so a missing plugin stops the start rather
        // than a job, and the first job's previews do not wait for it.
        spdlog::info("gpm serve: image plugin {}", imagePluginPath());
        srv = std::make_unique<server::ApiServer>(o, jobs::engineBackend());
        int port = srv->bind();
        std::printf("gpm serve: listening on http://%s:%d\n", o.host.c_str(), port);
        std::fflush(stdout);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gpm serve: error: %s\n", e.what());
        return 1;
    }
    onStopSignal(stopSignals, [&srv](int sig) {
        spdlog::info("gpm serve: signal {}, stopping (running jobs are queued again)", sig);
        srv->stop();
    });
    srv->run();
    srv->stop();
    spdlog::info("gpm serve: stopped");
    return 0;
}

} // namespace

void addServeCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<ServeArgs>();
    auto& o = args->options;
    auto* cmd = app.add_subcommand("serve", "Run the HTTP render job server (see docs/api.md)");
    cmd->add_option("--data", o.dataDir,
                    "Folder of the SQLite job store and job outputs (with --store postgresql://: "
                    "local scratch, default a temporary folder)");
    cmd->add_option("--store", o.storeUrl,
                    "Job store: sqlite (default, in --data) or postgresql://user@host:port/db "
                    "shared with `gpm worker` hosts (default $GPM_STORE)");
    cmd->add_option("--host", o.host, "Address to bind; other than 127.0.0.1 needs --token")
        ->capture_default_str();
    cmd->add_option("--port", o.port, "TCP port (0 = any free port, printed on start)")
        ->capture_default_str();
    cmd->add_option("--workers", o.queue.workers,
                    "Concurrent renders on this host (0 = none: only serve the API)")
        ->capture_default_str()
        ->check(CLI::Range(0, 64));
    cmd->add_option("--lease", o.queue.leaseSeconds,
                    "Seconds a claimed job stays ours without a heartbeat")
        ->capture_default_str()
        ->check(CLI::Range(0.5, 86400.0));
    cmd->add_option("--heartbeat", o.queue.heartbeatSeconds, "Seconds between lease renewals")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 3600.0));
    cmd->add_option("--token", o.token, "Bearer token clients must send (default $GPM_TOKEN)");
    cmd->add_option("--http-threads", o.httpThreads, "HTTP worker threads")
        ->capture_default_str()
        ->check(CLI::Range(2, 512));
    cmd->add_option("--max-attempts", o.queue.maxAttempts,
                    "Runs a job may start before a job that keeps dying is failed")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    cmd->add_option("--time-limit", o.limits.maxTimeLimit,
                    "Seconds a job may render (default and maximum of time_limit)")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--max-body-mb", args->maxBodyMb, "Largest request body, MiB")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--max-width", o.limits.maxWidth, "Largest image width")->capture_default_str();
    cmd->add_option("--max-height", o.limits.maxHeight, "Largest image height")
        ->capture_default_str();
    cmd->add_option("--max-spp", o.limits.maxSpp, "Most samples per pixel")->capture_default_str();
    cmd->add_option("--max-photons", o.limits.maxPhotons, "Most photons (caustic + global)")
        ->capture_default_str();
    cmd->add_option("--max-memory-mb", args->maxMemoryMb, "Largest estimated memory of a job, MiB")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--max-queue", o.limits.maxQueued, "Most queued jobs before 503")
        ->capture_default_str();
    cmd->callback([args, &exitCode] { exitCode = serve(*args); });
}

} // namespace gpm::cli
