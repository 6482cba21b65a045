// Whole renders through gpm::render (the Table 5.1 columns: cluster, merge, photon pass, render,
// total seconds) for the project's test scenes with gpm, pm and pt, plus rays per second and the
// process CPU seconds of each run (comparable on a shared machine).
// Run: build/benchmarks/render_bench [--scale S] [--scene brilliant,two_rooms,glass_sphere]
//      [--integrator gpm,pm,pt] [--spp N] [--threads N]
// --scale multiplies width, height and the photon targets (default 1 = the scene files as given).
// --alternate R: instead, each integrator (pm, gpm) prepares its photon pass once and their render
//   passes run R rounds, each round in --bands B bands (default 8) with the integrators' order
//   flipping from band to band (engine timeRenderPasses): the fair ratio on a shared machine,
//   whose load drifts within seconds by more than the difference being measured. --pixel-reuse F
//   sets photons.pixel_reuse (0: every sample its own estimate, the dissertation's render pass).
#include "engine/render.h"
#include "sceneformat/parser.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

using namespace gpm;

namespace {

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

double cpuSeconds() {
    return double(std::clock()) / CLOCKS_PER_SEC;
}

[[noreturn]] void usage(const char* why) {
    std::fprintf(stderr,
                 "render_bench: %s\nusage: render_bench [--scale S] [--scene a,b] "
                 "[--integrator gpm,pm,pt] [--spp N] [--threads N] [--alternate ROUNDS] "
                 "[--bands B] [--pixel-reuse F]\n",
                 why);
    std::exit(2);
}

// scenes/<name>.yaml, or nothing (with the reason on stderr).
std::optional<SceneDesc> loadScene(const std::string& name) {
    std::string path = std::string(GPM_SOURCE_DIR) + "/scenes/" + name + ".yaml";
    SceneParseResult parsed = parseSceneFile(path);
    if (!parsed.ok()) {
        std::fprintf(stderr, "render_bench: cannot parse %s\n", path.c_str());
        return std::nullopt;
    }
    return *parsed.scene;
}

IntegratorKind integratorOf(const std::string& name) {
    IntegratorKind k;
    if (!integratorFromString(name, k)) usage(("unknown integrator " + name).c_str());
    return k;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    if (v.empty()) return 0;
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double sum(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s;
}

// The render passes of the integrators over one scene in alternation; ratios against the first.
int alternate(const std::string& name, const SceneDesc& desc,
              const std::vector<std::string>& integrators, int rounds, int bands) {
    std::vector<IntegratorKind> kinds;
    for (const std::string& i : integrators) kinds.push_back(integratorOf(i));
    std::vector<RenderPassTimes> t;
    try {
        t = timeRenderPasses(desc, kinds, rounds, bands);
    } catch (const std::exception& ex) {
        std::printf("%s: failed: %s\n", name.c_str(), ex.what());
        return 1;
    }
    std::printf("%s %ux%u, %u spp, %llu caustic + %llu global photons, pixel_reuse %.3g, %d "
                "rounds of %d bands (ABBA)\n",
                name.c_str(), desc.render.width, desc.render.height, desc.render.spp,
                (unsigned long long)desc.render.photons.caustic,
                (unsigned long long)desc.render.photons.global, desc.render.photons.pixelReuse,
                rounds, bands);
    // The same seed traces the same photons: say so, or say where they differ.
    for (size_t i = 1; i < t.size(); ++i)
        for (const char* key : {"emitted", "caustic_stored", "global_stored"})
            if (t[i].prepare.number("photons", key) != t[0].prepare.number("photons", key))
                std::printf("  warning: photons.%s differs: %s %.0f, %s %.0f\n", key,
                            integrators[0].c_str(), t[0].prepare.number("photons", key),
                            integrators[i].c_str(), t[i].prepare.number("photons", key));
    std::printf("%-5s", "round");
    for (const std::string& i : integrators) std::printf(" %9s %9s", (i + "_s").c_str(), "cpu_s");
    for (size_t i = 1; i < integrators.size(); ++i)
        std::printf(" %9s", (integrators[i] + "/" + integrators[0]).c_str());
    std::printf("\n");
    std::vector<std::vector<double>> ratios(t.size());
    for (int r = 0; r < rounds; ++r) {
        std::printf("%-5d", r + 1);
        for (const RenderPassTimes& x : t)
            std::printf(" %9.3f %9.3f", x.wallSeconds[r], x.cpuSeconds[r]);
        for (size_t i = 1; i < t.size(); ++i) {
            ratios[i].push_back(t[i].wallSeconds[r] / t[0].wallSeconds[r]);
            std::printf(" %9.3f", ratios[i].back());
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    for (size_t i = 1; i < t.size(); ++i) {
        auto [lo, hi] = std::minmax_element(ratios[i].begin(), ratios[i].end());
        std::printf("%s / %s render pass: %.3f on the summed wall times, %.3f on CPU, per round "
                    "median %.3f (%.3f-%.3f)\n",
                    integrators[i].c_str(), integrators[0].c_str(),
                    sum(t[i].wallSeconds) / sum(t[0].wallSeconds),
                    sum(t[i].cpuSeconds) / sum(t[0].cpuSeconds), median(ratios[i]), *lo, *hi);
    }
    for (const RenderPassTimes& x : t)
        std::printf("  %-4s photon pass %.3f s; last round: queries %.0f, reused %.0f, NaN/Inf "
                    "samples %.0f\n",
                    toString(x.integrator), x.prepare.number("phases", "photon_pass_s"), x.queries,
                    x.reused, x.nanSamples);
    std::fflush(stdout);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    double scale = 1.0;
    int spp = 0, threads = 0, rounds = 0, bands = 8;
    float pixelReuse = -1;
    bool scenesGiven = false, integratorsGiven = false;
    std::vector<std::string> scenes = {"brilliant", "two_rooms", "glass_sphere"};
    std::vector<std::string> integrators = {"gpm", "pm", "pt"};
    if (const char* e = std::getenv("GPM_BENCH_SCALE")) scale = std::atof(e);
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) usage(("missing value after " + a).c_str());
            return argv[++i];
        };
        if (a == "--scale")
            scale = std::atof(value().c_str());
        else if (a == "--scene")
            scenes = split(value()), scenesGiven = true;
        else if (a == "--integrator")
            integrators = split(value()), integratorsGiven = true;
        else if (a == "--spp")
            spp = std::atoi(value().c_str());
        else if (a == "--threads")
            threads = std::atoi(value().c_str());
        else if (a == "--alternate")
            rounds = std::atoi(value().c_str());
        else if (a == "--bands")
            bands = std::atoi(value().c_str());
        else if (a == "--pixel-reuse")
            pixelReuse = float(std::atof(value().c_str()));
        else
            usage(("unknown argument " + a).c_str());
    }
    if (!(scale > 0) || scale > 4) usage("--scale must be in (0, 4]");
    if (rounds < 0) usage("--alternate needs a positive number of rounds");
    auto configured = [&](const SceneDesc& scene) {
        SceneDesc desc = scene;
        auto scaled = [&](uint32_t v) {
            return std::max<uint32_t>(1, uint32_t(std::lround(double(v) * scale)));
        };
        desc.render.width = scaled(desc.render.width);
        desc.render.height = scaled(desc.render.height);
        desc.render.photons.caustic =
            uint64_t(std::llround(double(desc.render.photons.caustic) * scale));
        desc.render.photons.global =
            uint64_t(std::llround(double(desc.render.photons.global) * scale));
        if (spp > 0) desc.render.spp = uint32_t(spp);
        if (threads > 0) desc.render.threads = uint32_t(threads);
        if (pixelReuse >= 0) desc.render.photons.pixelReuse = pixelReuse;
        return desc;
    };
    if (rounds > 0) {
        // pt has no photon pass; the diamond is the scene the ratio is asked of (issue 5).
        if (!integratorsGiven) integrators = {"pm", "gpm"};
        if (!scenesGiven) scenes = {"brilliant"};
        int rc = 0;
        for (const std::string& name : scenes) {
            std::optional<SceneDesc> scene = loadScene(name);
            if (!scene) return 1;
            rc |= alternate(name, configured(*scene), integrators, rounds, bands);
        }
        return rc;
    }

    std::printf("%-13s %-4s %9s %4s %8s %9s %9s %9s %9s %9s %9s %8s %12s %12s\n", "scene", "int",
                "size", "spp", "photons", "cluster_s", "merge_s", "photon_s", "render_s", "total_s",
                "cpu_s", "emitted", "rays/s", "photon_rays/s");
    std::fflush(stdout);
    for (const std::string& name : scenes) {
        std::optional<SceneDesc> scene = loadScene(name);
        if (!scene) return 1;
        for (const std::string& integ : integrators) {
            SceneDesc desc = configured(*scene);
            desc.render.integrator = integratorOf(integ);
            double c0 = cpuSeconds();
            RenderResult r;
            try {
                r = render(desc);
            } catch (const std::exception& ex) {
                std::printf("%-13s %-4s failed: %s\n", name.c_str(), integ.c_str(), ex.what());
                continue;
            }
            double cpu = cpuSeconds() - c0;
            const RenderStats& s = r.stats;
            double photonS = s.number("phases", "photon_pass_s");
            double renderS = s.number("phases", "render_s");
            char size[32];
            std::snprintf(size, sizeof size, "%ux%u", desc.render.width, desc.render.height);
            bool photonic = integ != "pt";
            std::printf(
                "%-13s %-4s %9s %4u %8llu %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f %8.2fM %12.3e "
                "%12.3e\n",
                name.c_str(), integ.c_str(), size, desc.render.spp,
                photonic ? (unsigned long long)desc.render.photons.caustic : 0ull,
                s.number("phases", "cluster_s"), s.number("phases", "merge_s"), photonS, renderS,
                s.number("phases", "total_s"), cpu, s.number("photons", "emitted") * 1e-6,
                renderS > 0 ? s.number("counts", "rays") / renderS : 0.0,
                photonS > 0 ? s.number("photons", "photon_rays") / photonS : 0.0);
            std::fflush(stdout);
            if (s.number("image", "nan_inf_pixels") > 0)
                std::printf("  warning: %.0f NaN/Inf pixels\n",
                            s.number("image", "nan_inf_pixels"));
        }
    }
    return 0;
}
