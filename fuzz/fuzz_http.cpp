// libFuzzer target: raw HTTP request bytes against the job server (server/ + jobs/ with the real
// parser and a fake, instant render). httplib has no public in-process dispatch, so the server
// runs once per process on a loopback ephemeral port and each input is sent on a new connection.
// "{job}" and "{cat}" in the input become the ids of a finished job and catalog made at start-up,
// so the per-job and per-catalog routes are reached.
#include "core/files.h"
#include "fuzz/fuzz_util.h"
#include "jobs/artifacts.h"
#include "server/api_server.h"

#include <OpenImageIO/imageio.h>
#include <httplib.h>
#include <spdlog/spdlog.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

namespace {

using namespace gpm;

// Real PNG/EXR files so the artifact and contact-sheet routes read what they would in production.
void writeImages(const Image& img, const std::string& dir, const std::string& name) {
    std::vector<float> px;
    for (auto& p : img.pixels) px.insert(px.end(), {p.x, p.y, p.z});
    for (const char* ext : {".png", ".exr"}) {
        std::string path = (std::filesystem::path(dir) / (name + ext)).string();
        auto out = OIIO::ImageOutput::create(path);
        if (!out) continue;
        OIIO::ImageSpec spec(img.width, img.height, 3,
                             ext[1] == 'p' ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
        if (out->open(path, spec)) {
            out->write_image(OIIO::TypeDesc::FLOAT, px.data());
            out->close();
        }
    }
}

jobs::RenderBackend fuzzBackend() {
    jobs::RenderBackend b;
    // As jobs::engineBackend(): default options, files only inside the upload.
    b.parseScene = [](const std::string& text, const std::string& name, const std::string& base) {
        return parseSceneText(text, name, base);
    };
    b.parseCatalog = [](const std::string& text, const std::string& name, const std::string& base) {
        return parseCatalogText(text, name, base);
    };
    b.printScene = [](const SceneDesc& s) { return printScene(s); };
    // A deterministic 4x4 "render": the fuzzer is after the HTTP layer, not the engine.
    b.render = [](const SceneDesc& s, const RenderControl&) {
        RenderResult r;
        r.image = Image(4, 4);
        for (auto& p : r.image.pixels) p = Vec3f(0.25f, 0.5f, 0.75f);
        r.stats.set("counts", "rays", int64_t(16), "rays");
        r.stats.set("phases", "render_s", 0.0, "s");
        r.stats.warn("fuzz render of " + s.name);
        return r;
    };
    b.writeOutputs = [](const RenderResult& r, const SceneDesc&, const std::string& dir,
                        const std::string& name) {
        writeImages(r.image, dir, name);
        auto p = [&](const char* ext) {
            return (std::filesystem::path(dir) / (name + ext)).string();
        };
        jobs::writeFileAtomic(p(".stats.json"), r.stats.toJson().dump(2));
        jobs::writeFileAtomic(p(".stats.md"), r.stats.toMarkdown());
    };
    return b;
}

// Sends `request` on a new loopback connection, half-closes, and reads until the server closes
// (bounded by a socket timeout; a real hang is caught by libFuzzer's -timeout).
// libFuzzer's SIGALRM (its -timeout watchdog) can interrupt connect(), which then fails with EINTR
// and is not restarted (the socket has a send timeout): that is not the server's fault, so
// connect() is retried on a new socket, and only a server unreachable for about a second (it died)
// is reported. send() and recv() retry on EINTR for the same reason.
int connectLoopback(int port) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(uint16_t(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    int lastErrno = 0;
    for (int attempt = 0; attempt < 20; ++attempt) {
        int fd = ::socket(AF_INET, SOCK_STREAM, 0);
        if (fd < 0) {
            std::fprintf(stderr, "fuzz_http: socket(): %s\n", std::strerror(errno));
            std::abort();
        }
        timeval tv{5, 0};
        setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
        if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) return fd;
        lastErrno = errno;
        std::fprintf(stderr, "fuzz_http: connect(): %s; retrying\n", std::strerror(lastErrno));
        ::close(fd);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::fprintf(stderr, "fuzz_http: cannot connect to the server for 1 s: %s\n",
                 std::strerror(lastErrno));
    std::abort(); // the server died or stopped accepting: that is a finding
}

std::string sendRequest(int port, const std::string& request) {
    int fd = connectLoopback(port);
    std::string out;
    size_t sent = 0;
    while (sent < request.size()) {
        ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break; // the server answered early (413) and closed
        sent += size_t(n);
    }
    ::shutdown(fd, SHUT_WR);
    char buf[8192];
    for (;;) {
        ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        out.append(buf, size_t(n));
    }
    ::close(fd);
    return out;
}

std::string fixtureText(const char* name) {
    std::string s;
    gpm::readFile((std::filesystem::path(GPM_FUZZ_FIXTURE) / name).string(), s);
    return s;
}

std::string idFrom(const std::string& response) {
    // {"id": "j..."}: the first "id" field of the JSON body.
    auto p = response.find("\"id\": \"");
    if (p == std::string::npos) return "";
    p += 7;
    return response.substr(p, response.find('"', p) - p);
}

struct Harness {
    fuzz::TempDir dir{"http", false};
    std::unique_ptr<server::ApiServer> srv;
    std::thread thread;
    int port = 0;
    std::string jobId = "jnone", catalogId = "cnone";

    Harness() {
        server::ServerOptions o;
        o.dataDir = (dir.path() / "data").string();
        o.port = 0;
        o.httpThreads = 2;
        o.queue.workers = 1;
        o.limits.maxBodyBytes = 1 << 20;
        o.limits.maxWidth = o.limits.maxHeight = 256;
        o.limits.maxSpp = 64;
        o.limits.maxPhotons = 100000;
        o.limits.maxQueued = 64;
        srv = std::make_unique<server::ApiServer>(o, fuzzBackend());
        port = srv->bind();
        thread = std::thread([this] { srv->run(); });
        httplib::Client c("127.0.0.1", port);
        c.set_read_timeout(30, 0);
        if (auto r =
                c.Post("/v1/jobs?name=seed", fixtureText("http_scene.yaml"), "application/yaml"))
            jobId = idFrom(r->body);
        httplib::MultipartFormDataItems cat = {
            {"scene", fixtureText("http_catalog.yaml"), "catalog.yaml", "application/yaml"},
            {"file", fixtureText("http_scene.yaml"), "http_scene.yaml", "application/yaml"}};
        if (auto r = c.Post("/v1/catalogs", cat)) catalogId = idFrom(r->body);
        // Let both finish so their artifacts exist.
        for (int i = 0; i < 200; ++i) {
            auto a = c.Get("/v1/jobs/" + jobId);
            auto b = c.Get("/v1/catalogs/" + catalogId);
            if (a && b && a->body.find("\"succeeded\"") != std::string::npos &&
                b->body.find("\"queued\"") == std::string::npos &&
                b->body.find("\"running\"") == std::string::npos)
                break;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        std::fprintf(stderr, "fuzz_http: server on port %d, job %s, catalog %s\n", port,
                     jobId.c_str(), catalogId.c_str());
    }
    ~Harness() {
        srv->stop();
        thread.join();
        srv.reset();
    }
};

Harness* g_harness = nullptr;

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
    for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size())
        s.replace(p, from.size(), to);
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    spdlog::set_level(spdlog::level::off);
    static Harness h;
    g_harness = &h;
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string req(reinterpret_cast<const char*>(data), size);
    replaceAll(req, "{job}", g_harness->jobId);
    replaceAll(req, "{cat}", g_harness->catalogId);
    (void)sendRequest(g_harness->port, req);
    return 0;
}
