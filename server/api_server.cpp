// The job server: its start and stop, the route table, authentication, request logging, error
// shaping, and the operations routes (dashboard, health, metrics, OpenAPI). Every handler answers
// JSON errors as {"errors": [{file, line, column, path, message}]} and never throws out (httplib's
// exception handler turns a stray exception into a 500 of the same shape). The jobs', catalogs'
// and submissions' handlers are in job_routes.cpp, catalog_routes.cpp and submission.cpp.
#include "server/server_impl.h"

#include "core/version.h"
#include "jobs/artifacts.h"

#include <spdlog/spdlog.h>

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;

namespace gpm::server {

using jobs::Job;
using jobs::JobState;

bool isLoopbackHost(const std::string& host) {
    return host == "127.0.0.1" || host == "::1" || host == "localhost";
}

namespace {

// One thread per open connection (up to `max`), instead of httplib's fixed pool: with a pool of
// N threads, N idle or trickling connections held every thread until their keep-alive timeout and
// new requests queued behind them (500 idle sockets stalled the server for minutes). The shared
// state outlives the queue, so a finishing thread never touches a destroyed object.
class ConnectionThreads : public httplib::TaskQueue {
public:
    explicit ConnectionThreads(size_t max) : m_state(std::make_shared<State>()) {
        m_state->max = max;
    }
    void enqueue(std::function<void()> fn) override {
        std::unique_lock<std::mutex> lk(m_state->mutex);
        // At the cap the accept loop waits here, so the kernel's backlog absorbs the excess.
        m_state->cv.wait(lk, [&] { return m_state->running < m_state->max; });
        ++m_state->running;
        std::thread([st = m_state, fn = std::move(fn)] {
            fn();
            std::lock_guard<std::mutex> g(st->mutex);
            --st->running;
            st->cv.notify_all();
        }).detach();
    }
    void shutdown() override {
        std::unique_lock<std::mutex> lk(m_state->mutex);
        m_state->cv.wait(lk, [&] { return m_state->running == 0; });
    }

private:
    struct State {
        std::mutex mutex;
        std::condition_variable cv;
        size_t running = 0, max = 0;
    };
    std::shared_ptr<State> m_state;
};
bool constantTimeEquals(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    unsigned char d = 0;
    for (size_t i = 0; i < a.size(); ++i) d |= (unsigned char)(a[i] ^ b[i]);
    return d == 0;
}

thread_local std::chrono::steady_clock::time_point t_requestStart;

// Debian's compiled httplib 0.11 listens with a backlog of 5, so a burst of clients waits for
// SYN retransmits (1 s and more). Calling listen() again on the bound socket raises the backlog.
void raiseListenBacklog(int port) {
    for (int fd = 3; fd < 4096; ++fd) {
        int accepting = 0;
        socklen_t len = sizeof accepting;
        if (getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &accepting, &len) != 0 || !accepting)
            continue;
        sockaddr_storage addr{};
        socklen_t alen = sizeof addr;
        if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &alen) != 0) continue;
        int p = addr.ss_family == AF_INET ? ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port)
                : addr.ss_family == AF_INET6
                    ? ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port)
                    : 0;
        if (p == port) ::listen(fd, 256);
    }
}

} // namespace

ApiServer::Impl::~Impl() {
    if (lockFd >= 0) ::close(lockFd);
}

void ApiServer::Impl::setup() {
    http.new_task_queue = [n = options.httpThreads] {
        return new ConnectionThreads(std::max<size_t>(size_t(n), 1024));
    };
    http.set_payload_max_length(size_t(options.limits.maxBodyBytes));
    http.set_keep_alive_max_count(100);
    http.set_read_timeout(30, 0);

    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        t_requestStart = std::chrono::steady_clock::now();
        requests++;
        // Refuse an oversized body by its declared length, before reading any of it.
        if (req.has_header("Content-Length")) {
            uint64_t len = 0;
            try {
                len = std::stoull(req.get_header_value("Content-Length"));
            } catch (...) {
            }
            if (len > options.limits.maxBodyBytes) {
                res.set_header("Connection", "close");
                sendError(res, 413,
                          "request body of " + std::to_string(len) +
                              " bytes exceeds this server's limit of " +
                              std::to_string(options.limits.maxBodyBytes) + " bytes");
                return httplib::Server::HandlerResponse::Handled;
            }
        }
        if (!options.token.empty() && req.path != "/healthz" && req.path != "/") {
            std::string auth = req.get_header_value("Authorization");
            const std::string prefix = "Bearer ";
            if (auth.rfind(prefix, 0) != 0 ||
                !constantTimeEquals(auth.substr(prefix.size()), options.token)) {
                res.set_header("WWW-Authenticate", "Bearer realm=\"gpm\"");
                sendError(res, 401,
                          auth.empty() ? "missing bearer token (Authorization: Bearer <token>)"
                                       : "wrong bearer token");
                return httplib::Server::HandlerResponse::Handled;
            }
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });

    http.set_exception_handler(
        [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "internal error";
            try {
                if (ep) std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            spdlog::error("{} {}: unhandled exception: {}", req.method, req.path, what);
            sendError(res, 500, "internal error: " + what);
        });

    http.set_error_handler(httplib::Server::HandlerWithResponse(
        [](const httplib::Request& req, httplib::Response& res) {
            if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
            std::string msg = res.status == 404   ? "no such route: " + req.method + " " + req.path
                              : res.status == 413 ? "request body exceeds this server's limit"
                              : res.status == 405 ? "method not allowed"
                                                  : "request failed";
            sendError(res, res.status, msg);
            return httplib::Server::HandlerResponse::Handled;
        }));

    http.set_logger([](const httplib::Request& req, const httplib::Response& res) {
        double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                              t_requestStart)
                        .count();
        spdlog::info("http {} {} {} {}B {:.1f}ms {}", req.method, req.path, res.status,
                     res.body.size(), ms, req.remote_addr);
    });

    registerRoutes();
    for (auto& d : defs) {
        auto h = d.handler;
        if (d.route.method == "GET")
            http.Get(d.regex, h);
        else
            http.Post(d.regex, h);
    }
}

void ApiServer::Impl::registerRoutes() {
    const char* id = "([a-z0-9]{2,40})";
    auto rx = [&](const std::string& pre, const std::string& post = "") { return pre + id + post; };
    // One table feeds both the registration and routes(), so the OpenAPI test sees the truth.
    add("GET", "/", "/", [](const httplib::Request&, httplib::Response& res) {
        res.set_content(dashboardHtml(), "text/html; charset=utf-8");
    });
    add("GET", "/healthz", "/healthz", [](const httplib::Request&, httplib::Response& res) {
        sendJson(res, 200, {{"status", "ok"}, {"version", gpmVersion()}});
    });
    add("GET", "/metrics", "/metrics",
        [this](const httplib::Request& q, httplib::Response& r) { metrics(q, r); });
    add("GET", "/v1/openapi.yaml", "/v1/openapi\\.yaml",
        [](const httplib::Request&, httplib::Response& res) {
            res.set_content(openapiYaml(), "application/yaml");
        });
    add("POST", "/v1/jobs", "/v1/jobs",
        [this](const httplib::Request& q, httplib::Response& r) { submitJob(q, r); });
    add("POST", "/v1/grades", "/v1/grades",
        [this](const httplib::Request& q, httplib::Response& r) { submitJob(q, r, true); });
    add("GET", "/v1/jobs", "/v1/jobs",
        [this](const httplib::Request& q, httplib::Response& r) { listJobs(q, r); });
    add("GET", "/v1/jobs/{id}", rx("/v1/jobs/"),
        [this](const httplib::Request& q, httplib::Response& r) { getJob(q, r); });
    add("GET", "/v1/jobs/{id}/image.exr", rx("/v1/jobs/", "/image\\.exr"),
        [this](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kExrFile, "image/x-exr");
        });
    add("GET", "/v1/jobs/{id}/preview.png", rx("/v1/jobs/", "/preview\\.png"),
        [this](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kPreviewFile, "image/png");
        });
    add("GET", "/v1/jobs/{id}/error.png", rx("/v1/jobs/", "/error\\.png"),
        [this](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kErrorPlotFile, "image/png",
                        "a render in one pass has no error estimate (render.passes, time_limit "
                        "or target_error make passes)");
        });
    add("GET", "/v1/jobs/{id}/samples.png", rx("/v1/jobs/", "/samples\\.png"),
        [this](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kSampleMapFile, "image/png",
                        "only adaptive renders have a sample map (render.adaptive)");
        });
    const char* notAGrade = "only grade jobs (POST /v1/grades) have one";
    add("GET", "/v1/jobs/{id}/grade", rx("/v1/jobs/", "/grade"),
        [this, notAGrade](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kGradeJsonFile, "application/json", notAGrade);
        });
    add("GET", "/v1/jobs/{id}/grade.md", rx("/v1/jobs/", "/grade\\.md"),
        [this, notAGrade](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kGradeMdFile, "text/markdown; charset=utf-8", notAGrade);
        });
    add("GET", "/v1/jobs/{id}/aset.png", rx("/v1/jobs/", "/aset\\.png"),
        [this](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kAsetFile, "image/png",
                        "only grade jobs that measure contrast have an ASET map");
        });
    add("GET", "/v1/jobs/{id}/tilt.png", rx("/v1/jobs/", "/tilt\\.png"),
        [this](const httplib::Request& q, httplib::Response& r) {
            getArtifact(q, r, jobs::kTiltPlotFile, "image/png",
                        "only grade jobs with a tilt sweep have a tilt plot");
        });
    add("GET", "/v1/jobs/{id}/stats", rx("/v1/jobs/", "/stats"),
        [this](const httplib::Request& q, httplib::Response& r) { getStats(q, r); });
    add("GET", "/v1/jobs/{id}/events", rx("/v1/jobs/", "/events"),
        [this](const httplib::Request& q, httplib::Response& r) { jobEvents(q, r); });
    add("GET", "/v1/jobs/{id}/log", rx("/v1/jobs/", "/log"),
        [this](const httplib::Request& q, httplib::Response& r) { getLog(q, r); });
    add("POST", "/v1/jobs/{id}/cancel", rx("/v1/jobs/", "/cancel"),
        [this](const httplib::Request& q, httplib::Response& r) { cancelJob(q, r); });
    add("POST", "/v1/catalogs", "/v1/catalogs",
        [this](const httplib::Request& q, httplib::Response& r) { submitCatalog(q, r); });
    add("GET", "/v1/catalogs/{id}", rx("/v1/catalogs/"),
        [this](const httplib::Request& q, httplib::Response& r) { getCatalog(q, r); });
    add("GET", "/v1/catalogs/{id}/contact.png", rx("/v1/catalogs/", "/contact\\.png"),
        [this](const httplib::Request& q, httplib::Response& r) { getContactSheet(q, r); });
}

void ApiServer::Impl::metrics(const httplib::Request&, httplib::Response& res) {
    auto counts = store->countByState();
    auto m = queue->metrics();
    std::ostringstream os;
    os << "# HELP gpm_queue_depth Jobs waiting for a worker.\n# TYPE gpm_queue_depth gauge\n"
       << "gpm_queue_depth " << counts[JobState::Queued] << "\n";
    os << "# HELP gpm_jobs Jobs in the store by state.\n# TYPE gpm_jobs gauge\n";
    for (auto& [state, n] : counts)
        os << "gpm_jobs{state=\"" << jobs::toString(state) << "\"} " << n << "\n";
    os << "# HELP gpm_workers Concurrent render slots.\n# TYPE gpm_workers gauge\n"
       << "gpm_workers " << queue->options().workers << "\n";
    os << "# HELP gpm_renders_running Renders in progress.\n# TYPE gpm_renders_running gauge\n"
       << "gpm_renders_running " << m.running << "\n";
    os << "# HELP gpm_renders_total Renders finished since start, by outcome.\n"
       << "# TYPE gpm_renders_total counter\n"
       << "gpm_renders_total{outcome=\"succeeded\"} " << m.rendersSucceeded << "\n"
       << "gpm_renders_total{outcome=\"failed\"} " << m.rendersFailed << "\n"
       << "gpm_renders_total{outcome=\"canceled\"} " << m.rendersCanceled << "\n";
    os << "# HELP gpm_render_seconds_total Wall time of successful renders since start.\n"
       << "# TYPE gpm_render_seconds_total counter\n"
       << "gpm_render_seconds_total " << m.renderSecondsTotal << "\n";
    os << "# HELP gpm_rays_total Rays traced by successful renders since start.\n"
       << "# TYPE gpm_rays_total counter\ngpm_rays_total " << m.raysTotal << "\n";
    os << "# HELP gpm_rays_per_second Rays per render second over successful renders.\n"
       << "# TYPE gpm_rays_per_second gauge\ngpm_rays_per_second "
       << (m.renderSecondsTotal > 0 ? m.raysTotal / m.renderSecondsTotal : 0.0) << "\n";
    os << "# HELP gpm_http_requests_total HTTP requests received.\n"
       << "# TYPE gpm_http_requests_total counter\ngpm_http_requests_total " << requests.load()
       << "\n";
    res.set_content(os.str(), "text/plain; version=0.0.4; charset=utf-8");
}

ApiServer::ApiServer(ServerOptions options, jobs::RenderBackend backend)
    : m_impl(std::make_unique<Impl>(std::move(options), std::move(backend))) {
    auto& o = m_impl->options;
    if (o.token.empty() && !isLoopbackHost(o.host))
        throw std::invalid_argument("refusing to listen on " + o.host +
                                    " without a token: pass --token (or GPM_TOKEN) or bind to "
                                    "127.0.0.1");
    if (o.dataDir.empty()) throw std::invalid_argument("no data folder (--data DIR)");
    fs::create_directories(o.dataDir);
    // One server per data folder: a second one would run the same jobs twice.
    std::string lockPath = (fs::path(o.dataDir) / "server.lock").string();
    m_impl->lockFd = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (m_impl->lockFd < 0 || ::flock(m_impl->lockFd, LOCK_EX | LOCK_NB) != 0)
        throw std::runtime_error("data folder " + o.dataDir + " is in use by another gpm server (" +
                                 lockPath + ")");
    std::error_code ec;
    fs::remove_all(fs::path(o.dataDir) / "staging", ec); // half-received uploads of a dead run
    m_impl->store = jobs::openJobStore(o.storeUrl, o.dataDir);
    m_impl->queue = std::make_unique<jobs::JobQueue>(*m_impl->store, m_impl->backend, o.queue);
    m_impl->setup();
}

ApiServer::~ApiServer() {
    stop();
}

int ApiServer::bind() {
    auto& o = m_impl->options;
    int port = o.port;
    if (port == 0)
        port = m_impl->http.bind_to_any_port(o.host);
    else if (!m_impl->http.bind_to_port(o.host, port))
        port = -1;
    if (port <= 0)
        throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port));
    m_impl->boundPort = port;
    raiseListenBacklog(port);
    m_impl->queue->start();
    spdlog::info("gpm server on http://{}:{} (store {}, {} worker(s){})", o.host, port,
                 m_impl->store->describe(), o.queue.workers,
                 o.token.empty() ? ", no token" : ", bearer token required");
    return port;
}

void ApiServer::run() {
    m_impl->http.listen_after_bind();
}

void ApiServer::stop() {
    if (!m_impl) return;
    std::lock_guard lk(m_impl->stopMutex);
    m_impl->stopping = true;
    m_impl->http.stop();
    m_impl->queue->stop();
}

int ApiServer::port() const {
    return m_impl->boundPort;
}
const std::vector<Route>& ApiServer::routes() const {
    return m_impl->routes;
}

} // namespace gpm::server
