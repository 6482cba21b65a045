// Atomic file writes, log appends and upload path checks for job folders.
#include "jobs/artifacts.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace gpm::jobs {

void writeFileAtomic(const std::string& path, const std::string& content) {
    fs::create_directories(fs::path(path).parent_path());
    std::string tmp = path + ".tmp";
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error("cannot write " + tmp);
    size_t done = 0;
    while (done < content.size()) {
        ssize_t n = ::write(fd, content.data() + done, content.size() - done);
        if (n <= 0) {
            ::close(fd);
            throw std::runtime_error("cannot write " + tmp);
        }
        done += size_t(n);
    }
    ::fsync(fd);
    ::close(fd);
    fs::rename(tmp, path);
}

void appendLine(const std::string& path, const std::string& line) {
    FILE* f = std::fopen(path.c_str(), "a");
    if (!f) return;
    std::fwrite(line.data(), 1, line.size(), f);
    std::fputc('\n', f);
    std::fclose(f);
}

std::string safeRelativePath(const std::string& name) {
    if (name.empty() || name.size() > 255) return "";
    if (name.front() == '/' || name.find('\\') != std::string::npos ||
        name.find('\0') != std::string::npos)
        return "";
    std::string out;
    std::stringstream ss(name);
    std::string part;
    while (std::getline(ss, part, '/')) {
        if (part.empty() || part == ".") continue;
        if (part == ".." || part.front() == '.') return "";
        for (unsigned char c : part)
            if (c < 0x20) return "";
        if (!out.empty()) out += '/';
        out += part;
    }
    return out;
}

} // namespace gpm::jobs
