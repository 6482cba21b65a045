// Routes, authentication, request logging and error shaping of the job server. Every handler
// answers JSON errors as {"errors": [{file, line, column, path, message}]} and never throws out
// (httplib's exception handler turns a stray exception into a 500 of the same shape).
#include "server/api_server.h"

#include "core/files.h"
#include "jobs/artifacts.h"
#include "server/contact_sheet.h"
#include "server/stats_table.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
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

json errorItem(const std::string& message, const std::string& path = "",
               const std::string& file = "", int line = 0, int column = 0) {
    return {
        {"file", file}, {"line", line}, {"column", column}, {"path", path}, {"message", message}};
}

void sendJson(httplib::Response& res, int status, const json& body) {
    res.status = status;
    // Request paths, names and scene keys echoed back may hold invalid UTF-8: replace it (U+FFFD)
    // rather than let dump() throw, which in the error handler would terminate the server.
    res.set_content(body.dump(2, ' ', false, json::error_handler_t::replace) + "\n",
                    "application/json");
}

void sendError(httplib::Response& res, int status, const std::string& message,
               const std::string& path = "") {
    sendJson(res, status, {{"errors", json::array({errorItem(message, path)})}});
}

json sceneErrorsJson(const std::vector<SceneError>& errors, bool warnings) {
    json arr = json::array();
    for (auto& e : errors)
        if (e.warning == warnings)
            arr.push_back(errorItem(e.message, e.path, e.file, e.line, e.column));
    return arr;
}

// Which representation the client asked for: ?format= wins over Accept.
std::string wantedFormat(const httplib::Request& req) {
    if (req.has_param("format")) return req.get_param_value("format");
    std::string accept = req.get_header_value("Accept");
    if (accept.find("text/markdown") != std::string::npos) return "md";
    if (accept.find("text/csv") != std::string::npos) return "csv";
    return "json";
}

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

// Streams a file in 64 KiB pieces (images can be large); false when it cannot be opened.
bool sendFile(httplib::Response& res, const std::string& path, const char* type) {
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    auto in = std::make_shared<std::ifstream>(path, std::ios::binary);
    if (ec || !*in) return false;
    res.set_content_provider(size_t(size), type,
                             [in](size_t offset, size_t length, httplib::DataSink& sink) {
                                 std::vector<char> buf(std::min<size_t>(length, 64 * 1024));
                                 in->seekg(std::streamoff(offset));
                                 in->read(buf.data(), std::streamsize(buf.size()));
                                 if (in->gcount() <= 0) return false;
                                 sink.write(buf.data(), size_t(in->gcount()));
                                 return true;
                             });
    return true;
}

} // namespace

struct ApiServer::Impl {
    using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;
    struct RouteDef {
        Route route;
        std::string regex;
        Handler handler;
    };

    ServerOptions options;
    jobs::RenderBackend backend;
    std::unique_ptr<jobs::JobStore> store;
    std::unique_ptr<jobs::JobQueue> queue;
    httplib::Server http;
    std::vector<RouteDef> defs;
    std::vector<Route> routes;
    int lockFd = -1;
    int boundPort = 0;
    std::atomic<uint64_t> requests{0};
    std::mutex stopMutex; // stop() from a signal thread and from the main thread

    Impl(ServerOptions o, jobs::RenderBackend b) : options(std::move(o)), backend(std::move(b)) {}

    ~Impl() {
        if (lockFd >= 0) ::close(lockFd);
    }

    void add(const char* method, const char* path, std::string regex, Handler h) {
        defs.push_back({{method, path}, std::move(regex), std::move(h)});
        routes.push_back({method, path});
    }

    void setup();
    void registerRoutes();

    // --- handlers ---
    void submitJob(const httplib::Request& req, httplib::Response& res);
    void submitCatalog(const httplib::Request& req, httplib::Response& res);
    void listJobs(const httplib::Request& req, httplib::Response& res);
    void getJob(const httplib::Request& req, httplib::Response& res);
    void getArtifact(const httplib::Request& req, httplib::Response& res, const char* file,
                     const char* type);
    void getStats(const httplib::Request& req, httplib::Response& res);
    void getLog(const httplib::Request& req, httplib::Response& res);
    void cancelJob(const httplib::Request& req, httplib::Response& res);
    void getCatalog(const httplib::Request& req, httplib::Response& res);
    void getContactSheet(const httplib::Request& req, httplib::Response& res);
    void metrics(const httplib::Request& req, httplib::Response& res);

    std::optional<Job> jobFromPath(const httplib::Request& req, httplib::Response& res);

    // The parts of a submission: scene text and uploaded files (relative path -> content).
    struct Upload {
        std::string text;
        std::vector<std::pair<std::string, std::string>> files;
        std::string name;
        int priority = 0;
        double timeLimit = 0;
    };
    bool readUpload(const httplib::Request& req, httplib::Response& res, Upload& up);
    bool queueFull(httplib::Response& res);
    // Writes the files into DIR/staging/<tmp>/input; returns that input folder.
    std::string stage(const Upload& up);
    // A shared store: the uploads also go into it (as `folder`/<name>) for remote workers.
    void putInputs(const std::string& folder, const Upload& up);
    // A job's output: streamed from its file (SQLite) or read from the store (PostgreSQL).
    bool sendArtifact(httplib::Response& res, const std::string& id, const char* file,
                      const char* type);
    bool readArtifact(const std::string& id, const char* file, std::string& out) const {
        return store->getArtifact("jobs/" + id + "/" + file, out);
    }
};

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
    add("GET", "/healthz", "/healthz", [this](const httplib::Request&, httplib::Response& res) {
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
    add("GET", "/v1/jobs/{id}/stats", rx("/v1/jobs/", "/stats"),
        [this](const httplib::Request& q, httplib::Response& r) { getStats(q, r); });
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

bool ApiServer::Impl::queueFull(httplib::Response& res) {
    auto counts = store->countByState();
    if (uint64_t(counts[JobState::Queued]) < options.limits.maxQueued) return false;
    res.set_header("Retry-After", "30");
    sendError(res, 503,
              "the queue is full (" + std::to_string(counts[JobState::Queued]) +
                  " jobs waiting, limit " + std::to_string(options.limits.maxQueued) +
                  "); retry later");
    return true;
}

bool ApiServer::Impl::readUpload(const httplib::Request& req, httplib::Response& res, Upload& up) {
    auto field = [&](const char* key) -> std::optional<std::string> {
        if (req.has_param(key)) return req.get_param_value(key);
        if (req.is_multipart_form_data() && req.has_file(key)) {
            auto f = req.get_file_value(key);
            if (f.filename.empty()) return f.content;
        }
        return std::nullopt;
    };
    if (req.is_multipart_form_data()) {
        bool haveScene = false;
        for (auto& [name, part] : req.files) {
            if (name == "scene") {
                up.text = part.content;
                haveScene = true;
                continue;
            }
            if (name == "name" || name == "priority" || name == "time_limit") continue;
            if (part.filename.empty()) {
                sendError(res, 400,
                          "unknown form field \"" + name +
                              "\" (expected scene, name, priority, time_limit or files)",
                          name);
                return false;
            }
            std::string rel = jobs::safeRelativePath(part.filename);
            if (rel.empty()) {
                sendError(res, 400,
                          "uploaded file name \"" + part.filename +
                              "\" would leave the job's folder (relative names only, no \"..\")",
                          "files");
                return false;
            }
            up.files.emplace_back(rel, part.content);
        }
        if (!haveScene) {
            sendError(res, 400, "multipart submission without a \"scene\" part", "scene");
            return false;
        }
    } else {
        std::string type = req.get_header_value("Content-Type");
        type = type.substr(0, type.find(';'));
        if (!type.empty() && type != "application/yaml" && type != "application/x-yaml" &&
            type != "text/yaml" && type != "text/x-yaml" && type != "text/plain" &&
            type != "application/octet-stream" && type != "application/x-www-form-urlencoded") {
            sendError(res, 415,
                      "unsupported Content-Type \"" + type +
                          "\": send the scene as application/yaml or "
                          "multipart/form-data");
            return false;
        }
        up.text = req.body;
    }
    if (up.text.find_first_not_of(" \t\r\n") == std::string::npos) {
        sendError(res, 400, "empty scene", "scene");
        return false;
    }
    if (auto n = field("name")) {
        if (n->size() > 200) {
            sendError(res, 400, "name longer than 200 characters", "name");
            return false;
        }
        up.name = *n;
    }
    if (auto p = field("priority")) {
        try {
            size_t used = 0;
            up.priority = std::stoi(*p, &used);
            if (used != p->size() || up.priority < -1000 || up.priority > 1000)
                throw std::out_of_range("priority");
        } catch (...) {
            sendError(res, 400, "priority must be an integer from -1000 to 1000", "priority");
            return false;
        }
    }
    if (auto t = field("time_limit")) {
        try {
            up.timeLimit = std::stod(*t);
        } catch (...) {
            up.timeLimit = -1;
        }
        if (!(up.timeLimit > 0)) {
            sendError(res, 400, "time_limit must be a positive number of seconds", "time_limit");
            return false;
        }
        if (up.timeLimit > options.limits.maxTimeLimit) {
            sendError(res, 422,
                      "time_limit " + std::to_string(up.timeLimit) +
                          " s exceeds this server's limit of " +
                          std::to_string(options.limits.maxTimeLimit) + " s",
                      "time_limit");
            return false;
        }
    }
    return true;
}

std::string ApiServer::Impl::stage(const Upload& up) {
    fs::path staging = fs::path(store->dataDir()) / "staging" / jobs::newId("s");
    fs::path input = staging / jobs::kInputDir;
    fs::create_directories(input);
    for (auto& [rel, content] : up.files) jobs::writeFileAtomic((input / rel).string(), content);
    return input.string();
}

void ApiServer::Impl::putInputs(const std::string& folder, const Upload& up) {
    if (store->filesAreLocal()) return;
    for (auto& [rel, content] : up.files) {
        std::string safe = jobs::safeRelativePath(rel);
        if (!safe.empty()) store->putArtifact(folder + "/" + safe, content);
    }
}

bool ApiServer::Impl::sendArtifact(httplib::Response& res, const std::string& id,
                                   const char* file, const char* type) {
    if (store->filesAreLocal())
        return sendFile(res, (fs::path(store->jobDir(id)) / file).string(), type);
    std::string data;
    if (!readArtifact(id, file, data)) return false;
    res.set_content(std::move(data), type);
    return true;
}

void ApiServer::Impl::submitJob(const httplib::Request& req, httplib::Response& res) {
    if (queueFull(res)) return;
    Upload up;
    if (!readUpload(req, res, up)) return;
    std::string key = req.get_header_value("Idempotency-Key");
    if (key.size() > 200) return sendError(res, 400, "Idempotency-Key longer than 200 characters");
    auto replay = [&](const Job& j) {
        if (j.sceneText != up.text)
            return sendError(
                res, 422, "Idempotency-Key \"" + key + "\" was already used for a different scene");
        res.set_header("Idempotent-Replayed", "true");
        res.set_header("Location", "/v1/jobs/" + j.id);
        json body = jobs::toJson(j);
        sendJson(res, 202, body);
    };
    if (!key.empty())
        if (auto existing = store->findByIdempotencyKey(key)) return replay(*existing);

    std::string input = stage(up);
    fs::path staging = fs::path(input).parent_path();
    struct Cleanup {
        fs::path p;
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(p, ec);
        }
    } cleanup{staging};

    SceneParseResult parsed = backend.parseScene(up.text, "scene.yaml", input);
    if (!parsed.ok()) {
        json body = {{"errors", sceneErrorsJson(parsed.errors, false)},
                     {"warnings", sceneErrorsJson(parsed.errors, true)}};
        if (body["errors"].empty()) body["errors"].push_back(errorItem("the scene is invalid"));
        return sendJson(res, 400, body);
    }
    auto violations = checkLimits(*parsed.scene, options.limits);
    if (!violations.empty()) {
        json errs = json::array();
        for (auto& v : violations) errs.push_back(errorItem(v.message, v.path, "scene.yaml"));
        return sendJson(res, 422, {{"errors", errs}});
    }

    Job job;
    job.id = jobs::newId("j");
    job.name = up.name.empty() ? parsed.scene->name : up.name;
    job.priority = up.priority;
    job.sceneText = up.text;
    for (auto& f : up.files) job.files.push_back(f.first);
    job.idempotencyKey = key;
    job.timeLimit = up.timeLimit;
    fs::path dir = store->jobDir(job.id);
    fs::create_directories(dir);
    fs::rename(input, dir / jobs::kInputDir);
    jobs::writeFileAtomic((dir / "scene.yaml").string(), up.text);
    // Before the insert: a remote worker may claim the job the moment it exists.
    putInputs("jobs/" + job.id + "/" + jobs::kInputDir, up);
    auto [stored, created] = store->insert(job);
    if (!created) {
        // Lost a race with an identical retry: keep the first job, drop this folder.
        std::error_code ec;
        fs::remove_all(dir, ec);
        return replay(stored);
    }
    spdlog::info("job {}: submitted -> queued (name \"{}\", priority {}, {} file(s))", stored.id,
                 stored.name, stored.priority, stored.files.size());
    queue->wake();
    res.set_header("Location", "/v1/jobs/" + stored.id);
    json body = jobs::toJson(stored);
    json warnings = sceneErrorsJson(parsed.errors, true);
    if (!warnings.empty()) body["warnings"] = warnings;
    sendJson(res, 202, body);
}

void ApiServer::Impl::submitCatalog(const httplib::Request& req, httplib::Response& res) {
    if (queueFull(res)) return;
    Upload up;
    if (!readUpload(req, res, up)) return;
    std::string key = req.get_header_value("Idempotency-Key");
    if (key.size() > 200) return sendError(res, 400, "Idempotency-Key longer than 200 characters");
    if (!backend.parseCatalog || !backend.printScene)
        return sendError(res, 501, "catalogs are not available on this server");

    std::string input = stage(up);
    fs::path staging = fs::path(input).parent_path();
    struct Cleanup {
        fs::path p;
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(p, ec);
        }
    } cleanup{staging};
    CatalogParseResult parsed = backend.parseCatalog(up.text, "catalog.yaml", input);
    if (parsed.hasErrors() || parsed.items.empty()) {
        json body = {{"errors", sceneErrorsJson(parsed.errors, false)},
                     {"warnings", sceneErrorsJson(parsed.errors, true)}};
        if (body["errors"].empty()) body["errors"].push_back(errorItem("the catalog has no items"));
        return sendJson(res, 400, body);
    }
    json errs = json::array();
    for (size_t i = 0; i < parsed.items.size(); ++i)
        for (auto& v : checkLimits(parsed.items[i].scene, options.limits))
            errs.push_back(errorItem(parsed.items[i].name + ": " + v.message,
                                     "items[" + std::to_string(i) + "]." + v.path, "catalog.yaml"));
    if (!errs.empty()) return sendJson(res, 422, {{"errors", errs}});
    auto counts = store->countByState();
    if (uint64_t(counts[JobState::Queued]) + parsed.items.size() > options.limits.maxQueued) {
        res.set_header("Retry-After", "30");
        return sendError(res, 503,
                         "the catalog's " + std::to_string(parsed.items.size()) +
                             " items do not fit in the queue; retry later");
    }

    jobs::Catalog cat;
    cat.id = jobs::newId("c");
    cat.name = up.name.empty() ? parsed.name : up.name;
    cat.idempotencyKey = key;
    cat.sceneText = up.text;
    std::vector<Job> items;
    json captions = json::object(); // the contact sheet's, as the CLI captions its own
    // Items print mesh paths as the base scene writes them: relative to the base's folder.
    std::string baseFolder = "catalogs/" + cat.id + "/" + jobs::kInputDir;
    {
        static const std::regex baseRx(R"((?:^|\n)base:\s*["']?([^"'\s#]+))");
        std::smatch m;
        if (std::regex_search(up.text, m, baseRx)) {
            std::string rel = jobs::safeRelativePath(m[1]);
            std::string sub = fs::path(rel).parent_path().string();
            if (!sub.empty()) baseFolder += "/" + sub;
        }
    }
    for (auto& item : parsed.items) {
        Job j;
        j.baseDir = baseFolder;
        j.name = item.name;
        captions[item.name] = catalogItemCaption(item.name, item.overrides);
        j.priority = up.priority;
        j.sceneText = backend.printScene(item.scene);
        for (auto& f : up.files) j.files.push_back(f.first);
        j.timeLimit = up.timeLimit;
        items.push_back(std::move(j));
    }
    fs::path dir = store->catalogDir(cat.id);
    fs::create_directories(dir);
    fs::rename(input, dir / jobs::kInputDir);
    jobs::writeFileAtomic((dir / "catalog.yaml").string(), up.text);
    jobs::writeFileAtomic((dir / "captions.json").string(), captions.dump());
    if (!store->filesAreLocal())
        store->putArtifact("catalogs/" + cat.id + "/captions.json", captions.dump());
    putInputs("catalogs/" + cat.id + "/" + jobs::kInputDir, up);
    auto [stored, created] = store->insertCatalog(cat, items);
    if (!created) {
        std::error_code ec;
        fs::remove_all(dir, ec);
        res.set_header("Idempotent-Replayed", "true");
    } else {
        spdlog::info("catalog {}: submitted with {} item(s)", stored.id, items.size());
        queue->wake();
    }
    json ids = json::array();
    for (auto& j : store->catalogItems(stored.id))
        ids.push_back({{"id", j.id}, {"name", j.name}, {"state", jobs::toString(j.state)}});
    res.set_header("Location", "/v1/catalogs/" + stored.id);
    sendJson(res, 202,
             {{"id", stored.id},
              {"name", stored.name},
              {"state", "queued"},
              {"items", ids},
              {"links",
               {{"self", "/v1/catalogs/" + stored.id},
                {"contact_sheet", "/v1/catalogs/" + stored.id + "/contact.png"}}}});
}

void ApiServer::Impl::listJobs(const httplib::Request& req, httplib::Response& res) {
    std::optional<JobState> state;
    if (req.has_param("state")) {
        state = jobs::parseJobState(req.get_param_value("state"));
        if (!state)
            return sendError(res, 400,
                             "unknown state \"" + req.get_param_value("state") +
                                 "\" (queued, running, succeeded, failed, canceled)",
                             "state");
    }
    auto intParam = [&](const char* k, int dflt, int lo, int hi, int& out) {
        out = dflt;
        if (!req.has_param(k)) return true;
        try {
            size_t used = 0;
            std::string v = req.get_param_value(k);
            out = std::stoi(v, &used);
            if (used == v.size() && out >= lo && out <= hi) return true;
        } catch (...) {
        }
        sendError(res, 400,
                  std::string(k) + " must be an integer from " + std::to_string(lo) + " to " +
                      std::to_string(hi),
                  k);
        return false;
    };
    int limit, offset;
    if (!intParam("limit", 50, 1, 500, limit) || !intParam("offset", 0, 0, 1 << 30, offset)) return;
    auto page = store->list(state, limit, offset);
    json arr = json::array();
    for (auto& j : page.jobs) arr.push_back(jobs::toJson(j));
    json body = {{"jobs", arr}, {"total", page.total}, {"limit", limit}, {"offset", offset}};
    if (offset + limit < page.total) {
        std::string next =
            "/v1/jobs?limit=" + std::to_string(limit) + "&offset=" + std::to_string(offset + limit);
        if (state) next += std::string("&state=") + jobs::toString(*state);
        body["links"] = {{"next", next}};
    }
    sendJson(res, 200, body);
}

std::optional<Job> ApiServer::Impl::jobFromPath(const httplib::Request& req,
                                                httplib::Response& res) {
    std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : "";
    auto job = jobs::isValidId(id) ? store->get(id) : std::nullopt;
    if (!job) sendError(res, 404, "no job with id \"" + id + "\"", "id");
    return job;
}

void ApiServer::Impl::getJob(const httplib::Request& req, httplib::Response& res) {
    if (auto job = jobFromPath(req, res)) sendJson(res, 200, jobs::toJson(*job));
}

void ApiServer::Impl::getArtifact(const httplib::Request& req, httplib::Response& res,
                                  const char* file, const char* type) {
    auto job = jobFromPath(req, res);
    if (!job) return;
    if (job->state == JobState::Succeeded && sendArtifact(res, job->id, file, type)) return;
    std::string why = job->state == JobState::Succeeded
                          ? "its output file is missing"
                          : std::string("it is ") + jobs::toString(job->state) +
                                (job->error.empty() ? "" : " (" + job->error + ")");
    sendError(res, 404, std::string("job ") + job->id + " has no " + file + ": " + why);
}

void ApiServer::Impl::getStats(const httplib::Request& req, httplib::Response& res) {
    auto job = jobFromPath(req, res);
    if (!job) return;
    std::string fmt = wantedFormat(req);
    if (fmt != "json" && fmt != "md" && fmt != "csv")
        return sendError(res, 400, "unknown format \"" + fmt + "\" (json, md, csv)", "format");
    std::string text;
    if (job->state != JobState::Succeeded || !readArtifact(job->id, jobs::kStatsJsonFile, text))
        return sendError(
            res, 404, "job " + job->id + " has no statistics: it is " + jobs::toString(job->state));
    if (fmt == "json") return res.set_content(text, "application/json");
    if (fmt == "md") {
        std::string md;
        readArtifact(job->id, jobs::kStatsMdFile, md);
        return res.set_content(md, "text/markdown; charset=utf-8");
    }
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) return sendError(res, 500, "the statistics file is corrupt");
    res.set_content(statsCsv(j), "text/csv; charset=utf-8");
}

void ApiServer::Impl::getLog(const httplib::Request& req, httplib::Response& res) {
    auto job = jobFromPath(req, res);
    if (!job) return;
    res.set_content(store->readLog(job->id), "text/plain; charset=utf-8");
}

void ApiServer::Impl::cancelJob(const httplib::Request& req, httplib::Response& res) {
    auto job = jobFromPath(req, res);
    if (!job) return;
    switch (queue->cancel(job->id)) {
    case jobs::JobQueue::CancelResult::NotFound:
        return sendError(res, 404, "no job with id \"" + job->id + "\"", "id");
    case jobs::JobQueue::CancelResult::AlreadyFinal: {
        auto now = store->get(job->id);
        return sendError(res, 409,
                         "job " + job->id + " already " +
                             jobs::toString(now ? now->state : job->state));
    }
    case jobs::JobQueue::CancelResult::Canceled:
        return sendJson(res, 200, jobs::toJson(*store->get(job->id)));
    case jobs::JobQueue::CancelResult::Canceling: {
        json body = jobs::toJson(*store->get(job->id));
        body["cancel_requested"] = true;
        return sendJson(res, 202, body);
    }
    }
}

void ApiServer::Impl::getCatalog(const httplib::Request& req, httplib::Response& res) {
    std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : "";
    auto cat = jobs::isValidId(id) ? store->getCatalog(id) : std::nullopt;
    if (!cat) return sendError(res, 404, "no catalog with id \"" + id + "\"", "id");
    auto items = store->catalogItems(cat->id);
    // The combined table: one row per item, one column per statistic any item reported.
    StatsTable table;
    json itemsJson = json::array();
    size_t done = 0;
    for (auto& j : items) {
        if (jobs::isFinal(j.state)) ++done;
        itemsJson.push_back(jobs::toJson(j));
        std::string text;
        json stats;
        if (j.state == JobState::Succeeded && readArtifact(j.id, jobs::kStatsJsonFile, text))
            stats = json::parse(text, nullptr, false);
        table.addRow(j.name, jobs::toString(j.state), stats.is_discarded() ? json() : stats);
    }
    std::string state = done == items.size() ? "done" : "running";
    if (wantedFormat(req) == "md")
        return res.set_content(table.toMarkdown(), "text/markdown; charset=utf-8");
    json body = {{"id", cat->id},
                 {"name", cat->name},
                 {"created_at", jobs::formatTime(cat->createdAt)},
                 {"state", state},
                 {"items_done", done},
                 {"items_total", items.size()},
                 {"items", itemsJson},
                 {"stats", table.toJson()},
                 {"links", {{"self", "/v1/catalogs/" + cat->id}}}};
    if (state == "done")
        body["links"]["contact_sheet"] = "/v1/catalogs/" + cat->id + "/contact.png";
    sendJson(res, 200, body);
}

void ApiServer::Impl::getContactSheet(const httplib::Request& req, httplib::Response& res) {
    std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : "";
    auto cat = jobs::isValidId(id) ? store->getCatalog(id) : std::nullopt;
    if (!cat) return sendError(res, 404, "no catalog with id \"" + id + "\"", "id");
    auto items = store->catalogItems(cat->id);
    size_t done = 0;
    for (auto& j : items) done += jobs::isFinal(j.state) ? 1 : 0;
    if (done < items.size())
        return sendError(res, 409,
                         "catalog " + cat->id + " is not finished (" + std::to_string(done) +
                             " of " + std::to_string(items.size()) + " items done)");
    fs::path sheet = fs::path(store->catalogDir(cat->id)) / "contact.png";
    static std::mutex sheetMutex; // one composition at a time; later requests reuse the file
    std::lock_guard lk(sheetMutex);
    if (!fs::exists(sheet)) {
        std::vector<std::string> previews, names;
        std::string text;
        if (!readFile((sheet.parent_path() / "captions.json").string(), text))
            store->getArtifact("catalogs/" + cat->id + "/captions.json", text);
        json captions = json::parse(text, nullptr, false); // none (older catalogs): names only
        for (auto& j : items) {
            fs::path preview = fs::path(store->jobDir(j.id)) / jobs::kPreviewFile;
            std::string data;
            // A shared store: the previews come from it into this host's folder first.
            if (!store->filesAreLocal() && !fs::exists(preview) &&
                readArtifact(j.id, jobs::kPreviewFile, data))
                jobs::writeFileAtomic(preview.string(), data);
            previews.push_back(preview.string());
            names.push_back(j.name);
        }
        std::string err;
        if (!writeCatalogContactSheet(previews, names, captions, sheet.string(), err))
            return sendError(res, 500, "contact sheet failed: " + err);
    }
    if (!sendFile(res, sheet.string(), "image/png"))
        sendError(res, 500, "cannot read the contact sheet");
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
                 m_impl->store->describe(), o.queue.workers, o.token.empty() ? ", no token" : ", bearer token required");
    return port;
}

void ApiServer::run() {
    m_impl->http.listen_after_bind();
}

void ApiServer::stop() {
    if (!m_impl) return;
    std::lock_guard lk(m_impl->stopMutex);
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
