// A temporary folder for one test, removed (with everything in it) when it goes out of scope.
// Shared by every test area: the name is unique per process and instance.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace gpm::test {

struct TempDir {
    std::filesystem::path path;
    explicit TempDir(const std::string& tag = "test") {
        path =
            std::filesystem::temp_directory_path() /
            ("gpm_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    // Writes `bytes` to path/name and returns that file's path.
    std::filesystem::path write(const std::string& name, const std::string& bytes) const {
        std::ofstream(path / name, std::ios::binary) << bytes;
        return path / name;
    }

private:
    static int& counter() {
        static int c = 0; // tests run on one thread per process
        return c;
    }
};

} // namespace gpm::test
