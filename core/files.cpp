// Whole-file reads and file-safe names.
#include "core/files.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gpm {

bool readFile(const std::string& path, std::string& out) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return true;
}

std::string safeFileName(const std::string& name, const std::string& fallback) {
    std::string out;
    for (char c : name) {
        const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ||
                          c == '.' || c == '=';
        out += keep ? c : '_';
    }
    while (!out.empty() && out.front() == '.') out.erase(out.begin());
    return out.empty() ? fallback : out;
}

} // namespace gpm
