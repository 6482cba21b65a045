// Abuse of a real `gpm serve` on loopback, each bounded in time: a client trickling its request,
// hundreds of idle connections, a 1 GiB declared body, a job past its time limit.
#include "tests/server/test_util.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

using gpm::test::ServerProcess;
using gpm::test::TempDir;
using gpm::test::sanitized;
using gpm::test::waitUntil;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

int connectLoopback(int port) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) return -1;
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(uint16_t(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// GET /healthz with a fresh client; the seconds it took (large when it failed).
double timedHealth(int port, int* status = nullptr) {
    httplib::Client c("127.0.0.1", port);
    c.set_connection_timeout(10, 0);
    c.set_read_timeout(20, 0);
    auto t = Clock::now();
    auto r = c.Get("/healthz");
    if (status) *status = r ? r->status : -1;
    return r ? secondsSince(t) : 1e9;
}

std::string tinyScene(int w, int h, int spp) {
    return "version: 1\nname: abuse\nrender: {integrator: pt, width: " + std::to_string(w) +
           ", height: " + std::to_string(h) + ", spp: " + std::to_string(spp) +
           ", max_depth: 8}\ncamera: {from: [0, 1, 3], to: [0, 0.5, 0]}\n"
           "materials:\n  m: {type: matte, color: 0.5}\n  g: {type: dielectric, ior: 1.5}\n"
           "lights:\n  - {type: area, center: [0, 2, 0], size: [0.5, 0.5], normal: [0, -1, 0], "
           "power: 20}\n"
           "objects:\n  - {type: quad, material: m, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], "
           "[1, 0, -1]]}\n"
           "  - {type: sphere, material: g, center: [0, 0.5, 0], radius: 0.4}\n";
}

} // namespace

TEST(ServerAbuse, SlowClientTricklingItsRequestDoesNotBlockOthers) {
    TempDir dir{"abuse"};
    ServerProcess srv((dir.path / "data").string());
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    const double trickle = sanitized() ? 6 : 10; // seconds the slow request takes to send
    std::atomic<bool> done{false}, sent{false};
    std::string slowReply;
    std::thread slow([&] {
        int fd = connectLoopback(port);
        if (fd < 0) {
            sent = done = true;
            return;
        }
        const std::string req =
            "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + std::string(40, 'a') +
            "\r\nConnection: close\r\n\r\n";
        auto start = Clock::now();
        for (size_t i = 0; i < req.size(); ++i) {
            ::send(fd, &req[i], 1, MSG_NOSIGNAL);
            auto due =
                start + std::chrono::duration<double>(trickle * double(i + 1) / double(req.size()));
            std::this_thread::sleep_until(due);
        }
        sent = true;
        timeval tv{10, 0};
        setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        char buf[4096];
        ssize_t n;
        while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) slowReply.append(buf, size_t(n));
        ::close(fd);
        done = true;
    });
    // While the slow request trickles in, normal requests keep being served quickly.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    double worst = 0;
    int served = 0, servedWhileTrickling = 0;
    while (!done && served < 200) {
        int status = 0;
        double t = timedHealth(port, &status);
        EXPECT_EQ(status, 200);
        if (status == 200 && !sent) ++servedWhileTrickling;
        worst = std::max(worst, t);
        ++served;
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    slow.join();
    std::printf("[          ] %d requests served during a %.0f s trickle, slowest %.3f s\n",
                servedWhileTrickling, trickle, worst);
    // The outcome, not a latency: requests kept being answered before the slow one was complete.
    // A server serving connections one at a time would answer the first only after the trickle.
    EXPECT_GT(servedWhileTrickling, 5) << "a normal request waited behind the slow client";
    // The slow request itself is answered too: a trickle is slow, not invalid.
    EXPECT_NE(slowReply.find("200"), std::string::npos) << slowReply.substr(0, 200);
}

TEST(ServerAbuse, FiveHundredIdleConnectionsDoNotStopNewRequests) {
    TempDir dir{"abuse"};
    ServerProcess srv((dir.path / "data").string());
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    const int idle = 500;
    std::vector<int> fds;
    for (int i = 0; i < idle; ++i) {
        int fd = connectLoopback(port);
        if (fd >= 0) fds.push_back(fd);
    }
    EXPECT_EQ(int(fds.size()), idle) << "could not open the idle connections";
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    // New requests while all of them stay open and silent.
    double worst = 0;
    for (int i = 0; i < 5; ++i) {
        int status = 0;
        worst = std::max(worst, timedHealth(port, &status));
        EXPECT_EQ(status, 200) << "request " << i;
    }
    std::printf("[          ] with %zu idle connections open: slowest of 5 requests %.3f s\n",
                fds.size(), worst);
    // A liveness bound, not a speed one: a starved pool took ~150 s (500 sockets × 5 s keep-alive
    // / 16 threads); 20 s leaves room for a loaded or sanitized run.
    EXPECT_LT(worst, 20.0) << "idle connections starve the server's threads";
    for (int fd : fds) ::close(fd);
    EXPECT_TRUE(srv.running());
}

TEST(ServerAbuse, OneGibibyteBodyIsRefusedWith413WithoutReadingIt) {
    TempDir dir{"abuse"};
    ServerProcess srv((dir.path / "data").string());
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    int fd = connectLoopback(port);
    ASSERT_GE(fd, 0);
    std::string head = "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                       "Content-Type: multipart/form-data; boundary=xyz\r\n"
                       "Content-Length: 1073741824\r\n\r\n";
    auto start = Clock::now();
    ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
    // Send the first 4 MiB (or until the server stops reading), never the rest.
    std::string chunk(64 << 10, 'x');
    size_t sent = 0;
    timeval tv{2, 0};
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    while (sent < (4u << 20)) {
        ssize_t n = ::send(fd, chunk.data(), chunk.size(), MSG_NOSIGNAL);
        if (n <= 0) break;
        sent += size_t(n);
    }
    timeval rtv{10, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &rtv, sizeof rtv);
    std::string reply;
    char buf[4096];
    ssize_t n;
    while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) {
        reply.append(buf, size_t(n));
        if (reply.find("\r\n\r\n") != std::string::npos && reply.find("}") != std::string::npos)
            break;
    }
    ::close(fd);
    double took = secondsSince(start);
    std::printf("[          ] sent %zu bytes of 1 GiB; reply after %.3f s\n", sent, took);
    EXPECT_EQ(reply.rfind("HTTP/1.1 413", 0), 0u) << reply.substr(0, 300);
    EXPECT_NE(reply.find("exceeds this server's limit"), std::string::npos) << reply;
    // The 413 came while at most 4 MiB of the declared 1 GiB had been sent: refused unread.
    EXPECT_TRUE(srv.running());
    int status = 0;
    timedHealth(port, &status);
    EXPECT_EQ(status, 200) << "the server still answers";
}

TEST(ServerAbuse, JobPastItsTimeLimitIsStoppedAndFailedWithTheReason) {
    TempDir dir{"abuse"};
    ServerProcess srv((dir.path / "data").string(), {"--workers", "1"});
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30, 0);
    // A render of minutes, with a 1 s limit.
    httplib::MultipartFormDataItems items = {
        {"scene", tinyScene(1024, 1024, 4096), "scene.yaml", "application/yaml"},
        {"time_limit", "1", "", ""}};
    auto r = c.Post("/v1/jobs", items);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    std::string id = json::parse(r->body)["id"];
    auto start = Clock::now();
    json job;
    bool final = waitUntil(
        [&] {
            auto g = c.Get("/v1/jobs/" + id);
            if (!g || g->status != 200) return false;
            job = json::parse(g->body, nullptr, false);
            std::string s = job.value("state", "");
            return s == "failed" || s == "succeeded" || s == "canceled";
        },
        30);
    double took = secondsSince(start);
    ASSERT_TRUE(final) << job.dump(2);
    std::printf("[          ] job final after %.2f s: %s\n", took, job.dump().c_str());
    EXPECT_EQ(job["state"], "failed");
    std::string err = job.value("error", "");
    EXPECT_NE(err.find("time limit"), std::string::npos) << err;
    // Stopped mid-render, not run to the end: its progress stayed far from done. (The time from
    // its 1 s limit is printed above, not asserted.)
    EXPECT_LT(job["progress"].value("fraction", 1.0), 0.5) << job.dump();
}
