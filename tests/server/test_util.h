// Helpers for server tests: temp folders, polling, a raw HTTP request, and a real `gpm serve`
// child process on a free loopback port that is stopped (or killed) by the test.
#pragma once

#include "jobs/job.h"
#include "tests/test_util.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace gpm::test {

// The first error message of an API error reply ({"errors": [{"message": ...}]}); "" if none.
inline std::string firstMessage(const httplib::Result& r) {
    if (!r) return "";
    nlohmann::json j = nlohmann::json::parse(r->body, nullptr, false);
    if (!j.is_object() || !j.contains("errors") || j["errors"].empty()) return "";
    return j["errors"][0].value("message", "");
}

// Runs args (args[0]: the program) in a child process with stdout and stderr in logPath.
inline pid_t spawnLogged(const std::vector<std::string>& args, const std::string& logPath) {
    pid_t pid = ::fork();
    if (pid == 0) {
        FILE* f = std::fopen(logPath.c_str(), "w");
        if (f) {
            ::dup2(fileno(f), 1);
            ::dup2(fileno(f), 2);
        }
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        std::_Exit(127);
    }
    return pid;
}

// A small Cornell-like scene for the path tracer (floor, optional back wall, glass ball);
// `extra` adds objects.
inline std::string ptBoxScene(int w, int h, int spp, const std::string& name,
                              const std::string& extra = "", bool backWall = true) {
    return "version: 1\nname: " + name + "\nrender: {integrator: pt, width: " + std::to_string(w) +
           ", height: " + std::to_string(h) + ", spp: " + std::to_string(spp) +
           ", max_depth: 6}\n"
           "camera: {from: [0, 1, 3.9], to: [0, 1, 0], up: [0, 1, 0], fov: 38}\n"
           "materials:\n  wall: {type: matte, color: 0.5}\n  glass: {type: dielectric, ior: 1.5}\n"
           "lights:\n  - {type: area, center: [0, 1.99, 0], size: [0.5, 0.5], normal: [0, -1, 0], "
           "color: 1, power: 40}\n"
           "objects:\n"
           "  - {id: floor, type: quad, material: wall, vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, "
           "1], [1, 0, -1]]}\n" +
           std::string(backWall ? "  - {id: back, type: quad, material: wall, vertices: [[-1, 0, "
                                  "-1], [1, 0, -1], [1, 2, -1], [-1, 2, -1]]}\n"
                                : "") +
           "  - {id: ball, type: sphere, material: glass, center: [0, 0.45, 0], radius: 0.45, "
           "subdivisions: 2}\n" +
           extra;
}

// A closed tetrahedron in OBJ, for upload tests.
inline const char* const kTetraObj = "v 0 0 0\nv 0.5 0 0\nv 0 0.5 0\nv 0 0 0.5\n"
                                     "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

// Sends `request` verbatim on a new loopback connection and returns what comes back before the
// server closes it (or `timeout` passes). Used where an HTTP client would not send what we need.
inline std::string rawRequest(int port, const std::string& request, double timeout = 5) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(uint16_t(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        return "";
    }
    timeval tv{long(timeout), 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    std::string out;
    char buf[4096];
    for (;;) {
        ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        out.append(buf, size_t(n));
        // Stop once a complete response with Content-Length arrived.
        auto head = out.find("\r\n\r\n");
        std::smatch m;
        static const std::regex lenRx("Content-Length: *([0-9]+)", std::regex::icase);
        std::string headers = head == std::string::npos ? "" : out.substr(0, head);
        if (head != std::string::npos && std::regex_search(headers, m, lenRx) &&
            out.size() >= head + 4 + std::stoul(m[1]))
            break;
    }
    ::close(fd);
    return out;
}

// A `gpm serve` child process. Its stdout+stderr go to DIR/server.log.
class ServerProcess {
public:
    ServerProcess(const std::string& dataDir, std::vector<std::string> extraArgs = {})
        : m_dataDir(dataDir), m_extra(std::move(extraArgs)) {}
    ~ServerProcess() { kill(SIGKILL); }

    // Starts and waits for the "listening" line; returns the port (0 on failure).
    int start(double timeout = 20) {
        std::filesystem::create_directories(m_dataDir);
        m_logs.push_back(m_dataDir + ".server" + std::to_string(m_logs.size()) + ".log");
        const std::string logPath = m_logs.back();
        std::vector<std::string> args = {GPM_BINARY, "serve", "--data", m_dataDir, "--port", "0"};
        args.insert(args.end(), m_extra.begin(), m_extra.end());
        m_pid = spawnLogged(args, logPath);
        m_port = 0;
        waitUntil(
            [&] {
                std::string log = readAll(logPath);
                std::smatch m;
                static const std::regex rx("listening on http://[^:]+:([0-9]+)");
                if (std::regex_search(log, m, rx)) m_port = std::stoi(m[1]);
                int status;
                if (m_port == 0 && ::waitpid(m_pid, &status, WNOHANG) == m_pid) {
                    m_pid = -1;
                    return true; // it exited: a refused start
                }
                return m_port > 0;
            },
            timeout);
        return m_port;
    }
    bool running() const { return m_pid > 0; }
    // Sends `sig` and waits for the process to exit; returns its exit status (-1 if not running).
    int kill(int sig) {
        if (m_pid <= 0) return -1;
        ::kill(m_pid, sig);
        int status = 0;
        ::waitpid(m_pid, &status, 0);
        m_pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    int port() const { return m_port; }
    std::string log() const {
        std::string all;
        for (auto& l : m_logs) all += readAll(l);
        return all;
    }

private:
    std::string m_dataDir;
    std::vector<std::string> m_extra;
    std::vector<std::string> m_logs;
    pid_t m_pid = -1;
    int m_port = 0;
};

} // namespace gpm::test
