// Output completeness checks for resumable batch renders.
#include "experiments/run_check.h"

#include "engine/output/output.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace gpm {

std::optional<RenderStats> readStatsFile(const std::string& path) {
    std::ifstream in(path);
    if (!in) return std::nullopt;
    try {
        nlohmann::json j = nlohmann::json::parse(in);
        return RenderStats::fromJson(j);
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

bool outputsComplete(const std::string& dir, const std::string& name, const std::string& hash,
                     int width, int height, std::string* why, RenderStats* statsOut) {
    namespace fs = std::filesystem;
    auto fail = [why](const std::string& m) {
        if (why) *why = m;
        return false;
    };
    fs::path base = fs::path(dir) / name;
    std::string exr = base.string() + ".exr", png = base.string() + ".png",
                js = base.string() + ".stats.json";
    std::error_code ec;
    if (!fs::exists(exr, ec)) return fail("no " + exr);
    if (!fs::exists(png, ec)) return fail("no " + png);
    std::optional<RenderStats> stats = readStatsFile(js);
    if (!stats) return fail(js + " missing or not valid JSON");
    const RenderStats::Entry* e = stats->find(kSceneHashSection, kSceneHashKey);
    const std::string* stored = e ? std::get_if<std::string>(&e->value) : nullptr;
    if (!stored) return fail(js + " has no scene hash");
    if (*stored != hash) return fail("scene changed (hash " + *stored + ", now " + hash + ")");
    try {
        Image im = readExr(exr);
        if (im.width != width || im.height != height)
            return fail(exr + " is " + std::to_string(im.width) + "x" + std::to_string(im.height));
    } catch (const std::exception& ex) {
        return fail(std::string("unreadable EXR: ") + ex.what());
    }
    if (statsOut) *statsOut = *stats;
    return true;
}

} // namespace gpm
