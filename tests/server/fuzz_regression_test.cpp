// Replays the requests fuzz_http found (fuzz/regressions/fuzz_http/) against an in-process
// server with the real parser and a fake render: after each one the server must still answer.
#include "server/api_server.h"
#include "tests/jobs/fake_backend.h"
#include "tests/server/test_util.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>

namespace fs = std::filesystem;
using namespace gpm;

namespace {

// Sends the bytes, half-closes (as the fuzz target does) and reads until the server closes.
std::string sendAndClose(int port, const std::string& request) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(uint16_t(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    timeval tv{5, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string out;
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
        ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
        ::shutdown(fd, SHUT_WR);
        char buf[4096];
        for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, size_t(n));
    }
    ::close(fd);
    return out;
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
    for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size())
        s.replace(p, from.size(), to);
}

} // namespace

TEST(FuzzRegression, ServerSurvivesEveryFoundRequest) {
    std::vector<fs::path> files;
    for (auto& e :
         fs::directory_iterator(fs::path(GPM_SOURCE_DIR) / "fuzz" / "regressions" / "fuzz_http"))
        if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    ASSERT_FALSE(files.empty());

    test::TempDir dir("fuzzreg");
    server::ServerOptions o;
    o.dataDir = (dir.path / "data").string();
    o.port = 0;
    o.httpThreads = 2;
    jobs::RenderBackend backend = test::fakeBackend(std::make_shared<test::FakeCounters>());
    backend.parseScene = [](const std::string& t, const std::string& n, const std::string& b) {
        return parseSceneText(t, n, b);
    };
    backend.parseCatalog = [](const std::string& t, const std::string& n, const std::string& b) {
        return parseCatalogText(t, n, b);
    };
    backend.printScene = [](const SceneDesc& s) { return printScene(s); };
    server::ApiServer srv(o, backend);
    int port = srv.bind();
    std::thread thread([&] { srv.run(); });

    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(10, 0);
    for (auto& f : files) {
        SCOPED_TRACE(f.filename().string());
        std::string req = test::readAll(f);
        replaceAll(req, "{job}", "jnotthere");
        replaceAll(req, "{cat}", "cnotthere");
        std::string resp = sendAndClose(port, req);
        // A reply, if any, is HTTP; and the server is still up afterwards.
        if (!resp.empty()) {
            EXPECT_EQ(resp.rfind("HTTP/1.1 ", 0), 0u) << resp.substr(0, 200);
        }
        auto h = c.Get("/healthz");
        ASSERT_TRUE(h);
        EXPECT_EQ(h->status, 200);
    }
    srv.stop();
    thread.join();
}
