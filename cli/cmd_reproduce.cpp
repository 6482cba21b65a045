// `gpm reproduce -o DIR [--scale F] [--results PATH] [--scenes DIR] [--pt-spp N]`: renders the
// dissertation's chapter 5 and 6 experiments (scenes/dissertation/), measures each finding (leak
// energy, caustic edge width, noise, LOD curves, Table 5.1 times) and writes a results page with
// small images and plots. Resumable: renders whose outputs match the scene hash are reused.
#include "cli/commands.h"
#include "experiments/batch.h"
#include "experiments/caustic_region.h"
#include "experiments/image_metrics.h"
#include "experiments/plot.h"
#include "experiments/table.h"
#include "experiments/uv_sphere.h"
#include "engine/output/output.h"
#include "sceneformat/parser.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace gpm::cli {
namespace {

namespace fs = std::filesystem;

struct ReproduceArgs {
    std::string outDir = "out/dissertation";
    std::string results; // default OUT/results.md
    std::string scenes = "scenes/dissertation";
    std::string commit;    // of the binary that rendered, named on the page
    std::string generator; // of the binary writing the page, when it differs (stored renders)
    double scale = 1.0;
    uint32_t ptSpp = 64;
    std::optional<uint32_t> threads;
    std::vector<std::string> only;
};

struct Run {
    std::string id, scene, figure, caption;
    std::function<void(SceneDesc&)> tweak;
    BatchResult result{}; // filled by the run
    SceneDesc desc{};
};

std::string machine() {
    std::ifstream in("/proc/cpuinfo");
    std::string line, model = "unknown CPU";
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores";
}

// A small PNG of the run's preview (at most `maxWidth` wide) for the results page.
void writeThumb(const std::string& preview, const std::string& out, int maxWidth) {
    using namespace OIIO;
    ImageBuf src(preview);
    if (!src.read(0, 0, true, TypeDesc::FLOAT)) throw std::runtime_error(src.geterror());
    const ImageSpec& s = src.spec();
    int w = std::min(maxWidth, s.width),
        h = std::max(1, int(std::lround(double(s.height) * w / s.width)));
    ImageBuf rgb = ImageBufAlgo::channels(src, 3, {0, 1, 2});
    ImageBuf small =
        w == s.width ? rgb : ImageBufAlgo::resize(rgb, "", 0, ROI(0, w, 0, h, 0, 1, 0, 3));
    if (!small.write(out, TypeDesc::UINT8)) throw std::runtime_error(small.geterror());
}

Mask rectMask(int w, int h, int x0, int y0, int x1, int y1) {
    Mask m{w, h, std::vector<uint8_t>(size_t(w) * h, 0)};
    for (int y = std::max(0, y0); y < std::min(h, y1); ++y)
        for (int x = std::max(0, x0); x < std::min(w, x1); ++x) m.inside[size_t(y) * w + x] = 1;
    return m;
}

// Median 10-90% edge width over radial lines (as radialEdgeWidth measures it) and the standard
// error of that median from the lines' spread (1.253 σ / √n, σ from the interquartile range).
struct EdgeWidth {
    double median = NAN, stdError = NAN;
};
std::optional<EdgeWidth> medianEdgeWidth(const Image& c, Vec2f centre, float radius) {
    const int rays = 64, samples = std::max(16, int(radius * 4));
    std::vector<double> w;
    for (int r = 0; r < rays; ++r) {
        float a = 2.0f * float(M_PI) * (float(r) + 0.5f) / float(rays);
        Vec2f outside{centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)};
        auto e =
            edgeWidth1090(sampleLine(c, outside, centre, samples), radius / double(samples - 1));
        if (e) w.push_back(*e);
    }
    if (w.size() < 4) return std::nullopt;
    std::sort(w.begin(), w.end());
    auto q = [&](double f) { return w[size_t(f * double(w.size() - 1))]; };
    return EdgeWidth{w[w.size() / 2],
                     1.253 * (q(0.75) - q(0.25)) / 1.349 / std::sqrt(double(w.size()))};
}

// 3x3 box mean (edge pixels average their in-image neighbours).
Image boxFiltered(const Image& c) {
    Image b = c;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            Vec3f sum{0, 0, 0};
            int n = 0;
            for (int yy = std::max(0, y - 1); yy <= std::min(c.height - 1, y + 1); ++yy)
                for (int xx = std::max(0, x - 1); xx <= std::min(c.width - 1, x + 1); ++xx)
                    sum = sum + c.pixels[size_t(yy) * c.width + xx], ++n;
            b.pixels[size_t(y) * c.width + x] = sum * (1.0f / float(n));
        }
    return b;
}

// The caustic layer's edge width, as measured (raw) and after a 3x3 box mean (box), and the raw
// width again from the centroid moved 2 px either way along x and y (shifted). Pixel noise moves
// the 10% and 90% crossings, and a caustic without one radial edge (the brilliant's scattered
// one) gives widths that depend on where the lines start; a comparison counts only when it comes
// out the same in every variant.
struct EdgeStat {
    std::optional<EdgeWidth> raw, box;
    std::vector<std::optional<EdgeWidth>> shifted;
};
std::optional<EdgeStat> causticEdgeWidth(const Image& im, const Mask& region) {
    Image c = aovImage(im, "caustic");
    if (c.pixels.empty() || region.count() < 4) return std::nullopt;
    auto ctr = centroid(c, &region);
    if (!ctr) return std::nullopt;
    float radius = float(2.0 * std::sqrt(double(region.count()) / M_PI)) + 4.0f;
    EdgeStat s{medianEdgeWidth(c, *ctr, radius), medianEdgeWidth(boxFiltered(c), *ctr, radius), {}};
    for (Vec2f d : {Vec2f{2, 0}, Vec2f{-2, 0}, Vec2f{0, 2}, Vec2f{0, -2}})
        s.shifted.push_back(medianEdgeWidth(c, *ctr + d, radius));
    return s;
}

// -1 (a narrower), 1 (a wider), 0 (no difference beyond two combined standard errors) when every
// variant agrees; 2 when they disagree (not robust); 3 when a variant has no usable width.
int compareEdges(const EdgeStat& a, const EdgeStat& b) {
    auto cmp = [](const std::optional<EdgeWidth>& x, const std::optional<EdgeWidth>& y) {
        if (!x || !y) return 3;
        double margin = 2 * std::hypot(x->stdError, y->stdError);
        return x->median + margin < y->median ? -1 : x->median > y->median + margin ? 1 : 0;
    };
    std::vector<int> v = {cmp(a.raw, b.raw), cmp(a.box, b.box)};
    for (size_t i = 0; i < a.shifted.size() && i < b.shifted.size(); ++i)
        v.push_back(cmp(a.shifted[i], b.shifted[i]));
    if (std::find(v.begin(), v.end(), 3) != v.end()) return 3;
    return std::all_of(v.begin(), v.end(), [&](int x) { return x == v[0]; }) ? v[0] : 2;
}
std::string edgeText(const EdgeStat& e) {
    auto one = [](const std::optional<EdgeWidth>& w) {
        return w ? fmtNumber(w->median, 3) + " ± " + fmtNumber(w->stdError, 2) + " px"
                 : std::string("-");
    };
    double lo = INFINITY, hi = -INFINITY;
    int missing = 0;
    for (auto& w : e.shifted)
        if (w)
            lo = std::min(lo, w->median), hi = std::max(hi, w->median);
        else
            ++missing;
    std::string moved =
        lo <= hi ? fmtNumber(lo, 3) + "-" + fmtNumber(hi, 3) + " px" : std::string("-");
    if (missing && lo <= hi) moved += ", " + std::to_string(missing) + " without";
    return one(e.raw) + " (3x3 mean: " + one(e.box) + "; moved centroid: " + moved + ")";
}

// The caustic layer's edge-normal width over a region (edgeNormalWidth): every edge measured
// across itself, so it needs no centre and holds for scattered beams as for one focus.
std::optional<EdgeNormalWidth> causticEdgeNormal(const Image& im, const Mask& region) {
    Image c = aovImage(im, "caustic");
    if (c.pixels.empty()) return std::nullopt;
    return edgeNormalWidth(c, &region);
}
std::string edgeNormalText(const std::optional<EdgeNormalWidth>& e) {
    return e ? fmtNumber(e->median, 3) + " ± " + fmtNumber(e->stdError, 2) + " px (" +
                   std::to_string(e->edges) + " edges)"
             : std::string("-");
}
// -1 (a narrower), 0 (within two combined standard errors), 1 (a wider).
int compareEdgeNormal(const EdgeNormalWidth& a, const EdgeNormalWidth& b) {
    double margin = 2 * std::hypot(a.stdError, b.stdError);
    return a.median + margin < b.median ? -1 : a.median > b.median + margin ? 1 : 0;
}

// The brilliant's caustic edge widths for one PM/GPM pair, over the floor part of PM's caustic
// region: edge-normal widths raw, on the 3x3 box mean, and with the stone's facets in.
struct BrilliantEdges {
    size_t region = 0, floor = 0;
    std::optional<EdgeNormalWidth> pm, gpm, pmBox, gpmBox, pmStone, gpmStone;
};
std::optional<BrilliantEdges> brilliantEdges(const Image& pmIm, const Image& gpmIm,
                                             const SceneDesc& desc) {
    auto reg = causticRegion(pmIm, false);
    auto floorReg = floorCausticRegion(pmIm, desc, 3);
    if (!reg || !floorReg) return std::nullopt;
    auto boxed = [](const Image& im) {
        Image out = im;
        out.aovs["caustic"] = boxFiltered(aovImage(im, "caustic")).pixels;
        return out;
    };
    BrilliantEdges e;
    e.region = reg->count(), e.floor = floorReg->count();
    e.pm = causticEdgeNormal(pmIm, *floorReg), e.gpm = causticEdgeNormal(gpmIm, *floorReg);
    e.pmBox = causticEdgeNormal(boxed(pmIm), *floorReg);
    e.gpmBox = causticEdgeNormal(boxed(gpmIm), *floorReg);
    e.pmStone = causticEdgeNormal(pmIm, *reg), e.gpmStone = causticEdgeNormal(gpmIm, *reg);
    return e;
}
// -1: GPM narrower beyond two combined standard errors, raw and on the 3x3 mean; 0 as wide; 1
// wider; 2 the two disagree; 3 not measurable.
int brilliantVerdict(const BrilliantEdges& e) {
    if (!e.pm || !e.gpm || !e.pmBox || !e.gpmBox) return 3;
    int c = compareEdgeNormal(*e.gpm, *e.pm), cb = compareEdgeNormal(*e.gpmBox, *e.pmBox);
    return c != cb ? 2 : c;
}
std::string brilliantEdgeText(const BrilliantEdges& e) {
    std::string s = "Caustic edge width on the floor (edge-normal) PM " + edgeNormalText(e.pm) +
                    ", GPM " + edgeNormalText(e.gpm) + "; on the 3x3 mean PM " +
                    edgeNormalText(e.pmBox) + ", GPM " + edgeNormalText(e.gpmBox) +
                    " (with the stone's facets in: PM " + edgeNormalText(e.pmStone) + ", GPM " +
                    edgeNormalText(e.gpmStone) + "): ";
    int v = brilliantVerdict(e);
    if (v == 3) return s + "not measurable: fewer than 3 usable edges.";
    return s +
           (v == 2   ? "not decided: the raw and 3x3-mean widths compare differently"
            : v < 0  ? "agrees: GPM's is narrower, beyond two standard errors"
            : v == 1 ? "differs: GPM's is wider, beyond two standard errors"
                     : "differs: GPM's is as wide as PM's, within two standard errors") +
           " (GPM/PM " + fmtNumber(e.gpm->median / e.pm->median, 3) + ", 3x3 mean " +
           fmtNumber(e.gpmBox->median / e.pmBox->median, 3) + ").";
}

struct LodPoint {
    double reduced, valid;
};
std::vector<LodPoint> lodCurve(const RenderStats& st) {
    std::vector<LodPoint> out;
    const RenderStats::Entry* e = st.find("grouping", "caustic_lod_csv");
    const std::string* s = e ? std::get_if<std::string>(&e->value) : nullptr;
    if (!s) return out;
    std::istringstream in(*s);
    std::string line;
    std::getline(in, line); // header
    while (std::getline(in, line)) {
        std::vector<std::string> c;
        std::stringstream ss(line);
        for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
        if (c.size() >= 3) out.push_back({std::stod(c[1]), std::stod(c[2])});
    }
    return out;
}

std::string f3(double v) {
    return fmtNumber(v, 3);
}
std::string phase(const Run& r, const char* k) {
    const RenderStats::Entry* e = r.result.stats.find("phases", k);
    return e ? fmtNumber(r.result.stats.number("phases", k), 4) : "-";
}

int runReproduce(const ReproduceArgs& a) {
    fs::path scenes(a.scenes);
    std::error_code ec;
    fs::create_directories(a.outDir, ec);
    // The 32,512-face sphere mesh: written when missing (it is committed; this regenerates it).
    fs::path mesh = scenes / "data" / "uv_sphere_128.ply";
    if (!fs::exists(mesh)) {
        fs::create_directories(mesh.parent_path(), ec);
        writeUvSpherePly(mesh.string(), 128, 128, 1.0f);
        std::fprintf(stderr, "wrote %s (%llu triangles)\n", mesh.c_str(),
                     (unsigned long long)uvSphereTriangleCount(128, 128));
    }
    auto integ = [](IntegratorKind k) { return [k](SceneDesc& s) { s.render.integrator = k; }; };
    auto withCaustic = [](SceneDesc& s) {
        if (std::find(s.render.aovs.begin(), s.render.aovs.end(), Aov::Caustic) ==
            s.render.aovs.end())
            s.render.aovs.push_back(Aov::Caustic);
    };
    auto gpmValid = [withCaustic](float v) {
        return [v, withCaustic](SceneDesc& s) {
            s.render.integrator = IntegratorKind::Gpm;
            s.render.grouping.validFraction = v;
            withCaustic(s);
        };
    };
    auto photon = [withCaustic](IntegratorKind k) {
        return [k, withCaustic](SceneDesc& s) {
            s.render.integrator = k;
            withCaustic(s);
        };
    };
    auto noPointLight = [](IntegratorKind k) {
        return [k](SceneDesc& s) {
            s.render.integrator = k;
            s.lights.erase(
                std::remove_if(s.lights.begin(), s.lights.end(),
                               [](const LightDesc& l) { return l.type == LightType::Point; }),
                s.lights.end());
        };
    };
    const uint32_t ptSpp = a.ptSpp;
    auto pt = [ptSpp](SceneDesc& s) {
        s.render.integrator = IntegratorKind::Pt;
        s.render.spp = ptSpp;
    };
    auto corner = [](IntegratorKind k, uint64_t global) {
        return [k, global](SceneDesc& s) {
            s.render.integrator = k;
            s.render.photons.global = global;
        };
    };
    // The brilliant at fewer caustic photons (× scale²), optionally under a smaller square light:
    // GPM's edge shows only where PM's k-NN radius is wider than the beams' penumbrae
    // (docs/gpm.md, "Edge sharpness against photon count").
    auto brilliantVariant = [withCaustic](IntegratorKind k, uint64_t caustic, float lightSize) {
        return [=](SceneDesc& s) {
            s.render.integrator = k;
            s.render.photons.caustic = caustic;
            if (lightSize > 0)
                for (LightDesc& l : s.lights)
                    if (l.type == LightType::Area) l.size = {lightSize, lightSize, 0.0f};
            withCaustic(s);
        };
    };
    const std::string sph = "fig5_1_glass_sphere.yaml", rooms = "fig5_7_two_rooms.yaml",
                      dia = "fig5_9_brilliant.yaml";
    std::vector<Run> runs = {
        {"sphere_gpm_unmerged", sph, "5.1", "GPM before merging", gpmValid(0.0001f)},
        {"sphere_gpm_15", sph, "5.2", "GPM, valid_fraction 0.2 (the dissertation's 15% stop)",
         gpmValid(0.2f)},
        {"sphere_gpm_30", sph, "5.3", "GPM, valid_fraction 0.87 (the dissertation's 30% stop)",
         gpmValid(0.87f)}, // 85.3 % valid at 25 % reduced, 88.2 % at 30 % (LOD curve)
        {"sphere_pm", sph, "5.4", "standard photon mapping", photon(IntegratorKind::Pm)},
        {"sphere_gpm", sph, "5.5", "GPM to 90% valid photons (the LOD curve's end)",
         gpmValid(0.9f)},
        {"bunny_gpm", "fig5_6_bunny.yaml", "5.6", "glass bunny, GPM", gpmValid(0.9f)},
        {"rooms_pm", rooms, "5.7", "two rooms, PM, N = 500", integ(IntegratorKind::Pm)},
        {"rooms_gpm", rooms, "5.8", "two rooms, GPM, N = 500", integ(IntegratorKind::Gpm)},
        {"rooms_pm_leak", rooms, "5.7", "PM without the right room's light",
         noPointLight(IntegratorKind::Pm)},
        {"rooms_gpm_leak", rooms, "5.8", "GPM without the right room's light",
         noPointLight(IntegratorKind::Gpm)},
        {"rooms_pt_leak", rooms, "5.8", "PT without the right room's light",
         noPointLight(IntegratorKind::Pt)},
        {"brilliant_pm", dia, "5.9", "round brilliant, PM", photon(IntegratorKind::Pm)},
        {"brilliant_gpm", dia, "5.10", "round brilliant, GPM", photon(IntegratorKind::Gpm)},
        {"brilliant_pt", dia, "5.11", "round brilliant, PT", pt},
        {"brilliant_pm_20k", dia, "5.9", "round brilliant, PM, fewer caustic photons",
         brilliantVariant(IntegratorKind::Pm, 20000, 0)},
        {"brilliant_gpm_20k", dia, "5.10", "round brilliant, GPM, fewer caustic photons",
         brilliantVariant(IntegratorKind::Gpm, 20000, 0)},
        {"brilliant_pm_small", dia, "5.9", "round brilliant, PM, 2 cm light, fewer photons",
         brilliantVariant(IntegratorKind::Pm, 50000, 0.02f)},
        {"brilliant_gpm_small", dia, "5.10", "round brilliant, GPM, 2 cm light, fewer photons",
         brilliantVariant(IntegratorKind::Gpm, 50000, 0.02f)},
        {"emerald_gpm", "fig5_12_emerald.yaml", "5.12", "emerald cut, GPM",
         integ(IntegratorKind::Gpm)},
        {"pear_gpm", "fig5_13_pear.yaml", "5.13", "pear cut, GPM", integ(IntegratorKind::Gpm)},
        {"several_gpm", "fig5_14_several.yaml", "5.14", "several diamonds, GPM",
         integ(IntegratorKind::Gpm)},
        {"corner_gpm_10k", "fig6_1_corner.yaml", "6.1", "corner, GPM, 10k global photons",
         corner(IntegratorKind::Gpm, 10000)},
        {"corner_gpm_20k", "fig6_1_corner.yaml", "6.1", "corner, GPM, 20k global photons",
         corner(IntegratorKind::Gpm, 20000)},
        {"corner_pm_20k", "fig6_1_corner.yaml", "6.1", "corner, PM, 20k global photons",
         corner(IntegratorKind::Pm, 20000)},
    };
    ParseOptions opt;
    opt.allowedPaths = {(scenes / "..").lexically_normal().string()};
    std::map<std::string, SceneDesc> parsed;
    int failures = 0;
    for (Run& r : runs) {
        if (!parsed.count(r.scene)) {
            SceneParseResult p = parseSceneFile((scenes / r.scene).string(), opt);
            for (auto& e : p.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
            if (!p.ok()) return 2;
            parsed[r.scene] = *p.scene;
        }
    }
    size_t index = 0;
    for (Run& r : runs) {
        ++index;
        r.desc = parsed[r.scene];
        r.tweak(r.desc);
        applyScale(r.desc, a.scale);
        if (a.threads) r.desc.render.threads = *a.threads;
        if (!a.only.empty() && std::find(a.only.begin(), a.only.end(), r.id) == a.only.end())
            continue;
        std::string tag =
            "[" + std::to_string(index) + "/" + std::to_string(runs.size()) + "] " + r.id;
        std::fprintf(stderr, "%s: %s %ux%u %u spp\n", tag.c_str(),
                     toString(r.desc.render.integrator), r.desc.render.width, r.desc.render.height,
                     r.desc.render.spp);
        r.result =
            renderBatchItem({r.desc, a.outDir, r.id, true, nullptr}, [&tag](const std::string& l) {
                if (l.rfind("render", 0) != 0)
                    std::fprintf(stderr, "%s: %s\n", tag.c_str(), l.c_str());
            });
        if (!r.result.ok) {
            std::fprintf(stderr, "%s: failed: %s\n", tag.c_str(), r.result.error.c_str());
            ++failures;
        } else {
            std::fprintf(stderr, "%s: %s (%.1f s)\n", tag.c_str(),
                         r.result.skipped ? "stored" : "done", r.result.wallSeconds);
        }
    }
    std::map<std::string, Run*> by;
    for (Run& r : runs) by[r.id] = &r;
    auto ok = [&](const std::string& id) { return by.count(id) && by[id]->result.ok; };

    // Results page and its images.
    fs::path results = a.results.empty() ? fs::path(a.outDir) / "results.md" : fs::path(a.results);
    fs::path imgDir = results.parent_path() / "results";
    fs::create_directories(imgDir, ec);
    std::string rel = "results/";
    std::ostringstream md;
    std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    md << "# The dissertation's experiments, reproduced\n\n"
       << "Written by `gpm reproduce -o " << a.outDir << " --scale " << a.scale << "` on " << date
       << ", machine: " << machine()
       << ", commit: " << (a.commit.empty() ? std::string("not given (--commit)") : a.commit)
       << (a.generator.empty() || a.generator == a.commit
               ? std::string(".")
               : " (renders); page written from those stored renders by commit " + a.generator +
                     ".");
    double renderSeconds = 0;
    for (Run& r : runs)
        if (r.result.ok) renderSeconds += r.result.stats.number("phases", "total_s");
    md << " The renders' total time is " << fmtNumber(renderSeconds, 4)
       << " s (sum of the runs' total s below; renders reused from the output folder keep the "
          "time they took when made).\n\n";
    if (a.scale != 1.0)
        md << "**Reduced settings:** this run used `--scale " << a.scale << "`: every image at "
           << a.scale << "× the dissertation's resolution and photon counts × " << a.scale * a.scale
           << " (photons per pixel kept), the same spp and depths, not the full settings "
              "(`--scale 1`, the default). Times below are for these reduced renders, so they are "
              "not comparable one to one with the dissertation's.\n\n";
    md << "PT renders use " << a.ptSpp << " spp (the dissertation used 20,000 for fig. 5.11).\n\n";

    auto image = [&](const std::string& id) -> std::string {
        if (!ok(id)) return "(not rendered)";
        std::string name = id + ".png";
        try {
            writeThumb((fs::path(a.outDir) / (id + ".png")).string(), (imgDir / name).string(),
                       256);
        } catch (const std::exception& e) {
            return std::string("(thumbnail failed: ") + e.what() + ")";
        }
        return "![" + id + "](" + rel + name + ")";
    };
    auto gnum = [&](const std::string& id, const char* key) {
        return ok(id) ? by[id]->result.stats.number("grouping", key, NAN) : NAN;
    };

    // Figs 5.1-5.4.
    md << "## Figs. 5.1-5.4: the glass sphere (32,512 faces)\n\n| fig. | run | image | reduced "
          "vertices % | valid photons % | caustic energy vs PM | caustic edge px (radial) | "
          "caustic edge px (edge-normal) |\n|---|---|---|---|---|---|---|---|\n";
    std::optional<Mask> region;
    double pmCaustic = NAN;
    if (ok("sphere_pm")) {
        region = causticRegion(by["sphere_pm"]->result.image, true);
        if (region)
            pmCaustic = meanLuminance(aovImage(by["sphere_pm"]->result.image, "caustic"), &*region);
    }
    std::map<std::string, EdgeStat> edge;
    std::map<std::string, EdgeNormalWidth> normalEdge;
    std::map<std::string, double> energy, reduced;
    const char* sphereGpm[] = {"sphere_gpm_unmerged", "sphere_gpm_15", "sphere_gpm_30",
                               "sphere_gpm"};
    for (const char* id :
         {"sphere_gpm_unmerged", "sphere_gpm_15", "sphere_gpm_30", "sphere_gpm", "sphere_pm"}) {
        if (!ok(id)) continue;
        const Image& im = by[id]->result.image;
        double e = region ? meanLuminance(aovImage(im, "caustic"), &*region) / pmCaustic : NAN;
        auto w = region ? causticEdgeWidth(im, *region) : std::nullopt;
        if (w) edge[id] = *w;
        auto nw = region ? causticEdgeNormal(im, *region) : std::nullopt;
        if (nw) normalEdge[id] = *nw;
        energy[id] = e;
        reduced[id] = gnum(id, "caustic_reduced_vertex_share");
        md << "| " << by[id]->figure << " | " << by[id]->caption << " | " << image(id) << " | "
           << f3(reduced[id]) << " | " << f3(gnum(id, "caustic_valid_photon_share")) << " | "
           << f3(e) << " | " << (w ? edgeText(*w) : "-") << " | " << edgeNormalText(nw) << " |\n";
    }
    md << "\nCaustic region: the focus under the sphere, i.e. the largest connected part of the "
          "pixels where PM's caustic layer exceeds 5% of its 99.9th percentile"
       << (region ? " (" + std::to_string(region->count()) + " px)" : std::string())
       << ". Caustic energy: mean of the caustic layer over that region, relative to PM. Edge: "
          "median 10-90% width of the caustic layer along 64 radial lines from the region's "
          "centroid, ± the standard error of that median from the lines' spread; measured also on "
          "the layer's 3x3 box mean and from the centroid moved 2 px along x and y (the range "
          "shown). Two widths differ when they are more than two combined standard errors apart "
          "in all six measurements. Edge-normal: the median 10-90% width of the caustic layer "
          "measured across each of its edges within the region, along the local gradient (edge "
          "pixels: Sobel gradient maxima in its top 5% or above half the strongest, 2 px apart, "
          "steps of at least 10% of the region's 99th percentile that keep to their side for "
          "1.5 px beyond each crossing, so hot pixels do not count; `edgeNormalWidth` in "
          "experiments/image_metrics.h), ± a bootstrap standard error of that median (a "
          "lower bound: edge pixels on one beam are not independent); it needs no centre. Two "
          "differ when more than two combined standard errors apart.\n\n";
    if (energy.count("sphere_gpm_unmerged")) {
        double u = energy["sphere_gpm_unmerged"];
        md << "- **Finding (5.1: no caustic before merging).** Unmerged GPM keeps " << f3(100 * u)
           << "% of PM's caustic energy; "
           << (u < 0.5 ? "agrees: the caustic is mostly lost before merging."
                       : "differs: our noise fallback (noise photons joining a valid neighbour "
                         "group, docs/gpm.md) keeps the caustic the dissertation lost; the dropped "
                         "flux share is " +
                             f3(gnum("sphere_gpm_unmerged", "caustic_dropped_flux_share")) + "%.")
           << "\n";
    }
    // The dissertation's stops are at 15% and 30% reduced vertices; ours stop at a valid-photon
    // fraction, so judge by the reduced share each render reached, not by its label.
    const char* near30 = nullptr;
    for (const char* id : sphereGpm)
        if (energy.count(id) && !std::isnan(reduced[id]) &&
            (!near30 || std::abs(reduced[id] - 30) < std::abs(reduced[near30] - 30)))
            near30 = id;
    if (near30 && energy.count("sphere_gpm_unmerged")) {
        md << "- **Finding (5.2-5.3: the caustic appears by 15% and 30% reduced, and at 30% "
              "matches PM).** GPM's caustic energy relative to PM at the reduced vertex share "
              "each render reached:";
        const char* sep = " ";
        for (const char* id : sphereGpm)
            if (energy.count(id))
                md << sep << f3(reduced[id]) << "% → " << f3(100 * energy[id]) << "%", sep = ", ";
        double r = reduced[near30], e = energy[near30];
        bool at30 = std::abs(r - 30) <= 5, match = e > 0.8 && e < 1.2;
        const char* first = nullptr; // the least-merged render within 20% of PM's energy
        for (const char* id : sphereGpm)
            if (energy.count(id) && energy[id] > 0.8 && energy[id] < 1.2 &&
                (!first || reduced[id] < reduced[first]))
                first = id;
        md << ". ";
        if (energy.count("sphere_gpm_15")) {
            double e15 = energy["sphere_gpm_15"];
            md << "The caustic appears by the " << f3(reduced["sphere_gpm_15"]) << "% stop ("
               << f3(100 * e15) << "% of PM's energy, from "
               << f3(100 * energy["sphere_gpm_unmerged"])
               << "% unmerged): " << (e15 > 0.25 ? "agrees. " : "differs. ");
        }
        if (at30)
            md << "At " << f3(r) << "% reduced it has " << f3(100 * e)
               << "% of PM's: " << (match ? "agrees." : "differs: not within 20% of PM.");
        else
            md << "No render stopped within 5 points of 30% reduced (nearest: " << near30 << " at "
               << f3(r) << "%), so the match at 30% is not measured here; "
               << (first ? std::string("within 20% of PM's energy first at ") + f3(reduced[first]) +
                               "% reduced (" + first + ")."
                         : std::string("no render comes within 20% of PM's energy."));
        md << "\n";
    }
    if (edge.count("sphere_pm") && near30) {
        md << "- **Finding (5.3 vs 5.4: sharper edge than PM).** Caustic edge width PM "
           << edgeText(edge["sphere_pm"]);
        for (const char* id : {"sphere_gpm_30", "sphere_gpm"})
            if (edge.count(id))
                md << ", " << id << " (" << f3(reduced[id]) << "% reduced) " << edgeText(edge[id]);
        md << ": ";
        // Judge the render nearest the dissertation's 30% stop, else the fully merged one.
        const char* g = edge.count(near30) ? near30 : edge.count("sphere_gpm") ? "sphere_gpm" : "";
        if (!*g)
            md << "not measurable (no usable radial step).";
        else {
            int c = compareEdges(edge[g], edge["sphere_pm"]);
            md << (c < 0    ? std::string("agrees: ") + g + " is narrower."
                   : c == 1 ? std::string("differs: ") + g + " is wider."
                   : c == 0 ? std::string("differs: ") + g +
                                  " is as wide as PM, within two standard errors."
                   : c == 2 ? std::string("not decided: ") + g +
                                  " compares differently with PM in the raw, 3x3-mean and "
                                  "moved-centroid measurements."
                            : std::string("not measurable (too few radial lines with a step)."));
        }
        if (normalEdge.count("sphere_pm") && normalEdge.count(g)) {
            int c = compareEdgeNormal(normalEdge[g], normalEdge["sphere_pm"]);
            md << " Edge-normal width PM " << edgeNormalText(normalEdge["sphere_pm"]);
            for (const char* id : {"sphere_gpm_30", "sphere_gpm"})
                if (normalEdge.count(id)) md << ", " << id << " " << edgeNormalText(normalEdge[id]);
            md << ": " << g
               << (c < 0    ? " is narrower beyond two standard errors."
                   : c == 1 ? " is wider beyond two standard errors."
                            : " is as wide as PM, within two standard errors.");
        }
        md << "\n";
    }
    md << "\n";

    // Figs 5.5-5.6: LOD curves.
    md << "## Figs. 5.5-5.6: valid photons against reduced vertices\n\n";
    std::vector<PlotSeries> lod;
    for (auto [id, label] :
         {std::pair{"sphere_gpm", "glass sphere"}, std::pair{"bunny_gpm", "glass bunny"}}) {
        if (!ok(id)) continue;
        auto c = lodCurve(by[id]->result.stats);
        PlotSeries s{label, {}, {}};
        for (auto& p : c) s.x.push_back(p.reduced), s.y.push_back(p.valid);
        lod.push_back(s);
        if (!c.empty()) {
            double at90 = NAN;
            for (auto& p : c)
                if (p.valid >= 90) {
                    at90 = p.reduced;
                    break;
                }
            md << "- " << label << ": " << c.size() << " rounds, " << f3(c.back().valid)
               << "% valid at " << f3(c.back().reduced) << "% reduced; 90% valid first reached at "
               << f3(at90) << "% reduced. "
               << "Dissertation: converges near " << (std::string(id) == "sphere_gpm" ? "30" : "50")
               << "% reduced, 90% valid.\n";
        }
    }
    if (!lod.empty()) {
        PlotOptions po;
        po.title = "LOD curve: valid photons vs reduced vertices";
        po.xLabel = "reduced vertices (%)";
        po.yLabel = "valid photons (%)";
        writePlotPng((imgDir / "lod_curves.png").string(), lod, po);
        writePlotSvg((imgDir / "lod_curves.svg").string(), lod, po);
        md << "\n![LOD curves](" << rel << "lod_curves.png) ([SVG](" << rel
           << "lod_curves.svg)). Bunny: " << image("bunny_gpm") << "\n\n";
    }

    // Figs 5.7-5.8: leakage.
    md << "## Figs. 5.7-5.8: light leakage through a zero-thickness wall\n\n";
    md << "| PM | GPM |\n|---|---|\n| " << image("rooms_pm") << " | " << image("rooms_gpm")
       << " |\n| " << image("rooms_pm_leak") << " | " << image("rooms_gpm_leak") << " |\n\n";
    std::map<std::string, double> leak;
    for (const char* id : {"rooms_pm_leak", "rooms_gpm_leak", "rooms_pt_leak"}) {
        if (!ok(id)) continue;
        const Image& im = by[id]->result.image;
        const SceneDesc& s = by[id]->desc;
        // Right room: right of the divider's projection (x = 0 at the front edge z = 1), with a
        // margin.
        Vec2f front = projectToPixel(s.camera, im.width, im.height, {0.0f, 0.0f, 1.0f});
        int x0 = int(std::ceil(front.x)) + std::max(2, im.width / 50);
        Mask right = rectMask(im.width, im.height, x0, 0, im.width, im.height);
        Mask left = rectMask(im.width, im.height, 0, 0, im.width - x0, im.height);
        leak[id] = meanLuminance(im, &right) / std::max(1e-12, meanLuminance(im, &left));
    }
    md << "Leak: mean luminance of the right room (no light of its own in these renders) over the "
          "left room's.\n\n| method | leak (right/left) |\n|---|---|\n";
    for (auto& [id, v] : leak) md << "| " << id << " | " << fmtNumber(v, 3) << " |\n";
    if (leak.count("rooms_pm_leak") && leak.count("rooms_gpm_leak")) {
        double p = leak["rooms_pm_leak"], g = leak["rooms_gpm_leak"],
               t = leak.count("rooms_pt_leak") ? leak["rooms_pt_leak"] : NAN;
        md << "\n- **Finding (PM leaks, GPM does not).** PM's right room gets " << fmtNumber(p, 3)
           << " of the left room's brightness, GPM's " << fmtNumber(g, 3)
           << ", path tracing's (no leak possible) " << fmtNumber(t, 3) << ": "
           << (g < p * 0.5 ? "agrees." : "differs.") << "\n";
    }
    md << "\n";

    // Figs 5.9-5.11.
    md << "## Figs. 5.9-5.11: the round brilliant\n\n| PM (5.9) | GPM (5.10) | PT (5.11) "
          "|\n|---|---|---|\n| "
       << image("brilliant_pm") << " | " << image("brilliant_gpm") << " | " << image("brilliant_pt")
       << " |\n\n";
    if (ok("brilliant_pm") && ok("brilliant_gpm")) {
        auto reg = causticRegion(by["brilliant_pm"]->result.image, false);
        auto e = brilliantEdges(by["brilliant_pm"]->result.image, by["brilliant_gpm"]->result.image,
                                by["brilliant_pm"]->desc);
        if (reg && e) {
            md << "Caustic region: pixels where PM's caustic layer exceeds 5% of its 99.9th "
                  "percentile ("
               << e->region << " px); for the edge, the floor part of it (" << e->floor
               << " px): the caustic layer also holds the stone's own facets, whose sharp "
                  "geometric edges are the same for both methods, so the stone's projected "
                  "triangles, grown 3 px, are left out (`floorCausticRegion`). Edge: the "
                  "edge-normal width as for the sphere, in both renders (the same "
               << by["brilliant_pm"]->desc.render.photons.caustic
               << " caustic photons each), and on the layers' 3x3 box mean; GPM's is narrower "
                  "when it is so beyond two combined standard errors in both. The radial width is "
                  "not used: it needs one focus around a centroid, and this caustic has none.\n\n"
               << "- **Finding (PM blurry, GPM sharp).** " << brilliantEdgeText(*e);
            md << "\n";
            if (ok("brilliant_pt")) {
                double np = boxResidualNoise(by["brilliant_pt"]->result.image, &*reg);
                double ng = boxResidualNoise(by["brilliant_gpm"]->result.image, &*reg);
                double mp = meanLuminance(by["brilliant_pt"]->result.image, &*reg);
                // The residual also counts sharp detail (GPM's caustic edges), so it is only an
                // upper bound on noise: it can show PT noisier than GPM, not GPM as noisy as PT.
                double npm = boxResidualNoise(by["brilliant_pm"]->result.image, &*reg);
                double ratio = np / std::max(1e-12, ng);
                md << "- **Finding (path tracing still noisy).** Pixel residual (RMS of luminance "
                      "minus its 3x3 mean) in the caustic region: PT at "
                   << a.ptSpp << " spp " << f3(np) << " (" << f3(100 * np / std::max(1e-12, mp))
                   << "% of its mean), GPM " << f3(ng) << ", PM " << f3(npm) << "; PT/GPM "
                   << f3(ratio) << ": "
                   << (ratio > 1.25  ? "agrees: PT's residual is the larger."
                       : ratio < 0.8 ? "differs: GPM's residual is the larger."
                                     : "differs: no clear difference (within 25%).")
                   << "\n";
            }
        }
    }
    // The same stone at fewer photons, and under a near-point light: where PM's k-NN radius is
    // wider than the beams' penumbrae, GPM's cut at the group boundaries can show.
    for (auto [pmId, gpmId, light, what] :
         {std::tuple{"brilliant_pm_20k", "brilliant_gpm_20k", "", "the dissertation's light"},
          std::tuple{"brilliant_pm_small", "brilliant_gpm_small", ", 2 cm light",
                     "the area light shrunk to a 2 cm square (same place and power)"}}) {
        if (!ok(pmId) || !ok(gpmId)) continue;
        const SceneDesc& d = by[pmId]->desc;
        auto e = brilliantEdges(by[pmId]->result.image, by[gpmId]->result.image, d);
        md << "\n| " << by[pmId]->caption << " | " << by[gpmId]->caption << " |\n|---|---|\n| "
           << image(pmId) << " | " << image(gpmId) << " |\n\n"
           << "- **Finding (PM blurry, GPM sharp, at " << d.render.photons.caustic
           << " caustic photons" << light << ").** The same scene with " << what << " and "
           << d.render.photons.caustic
           << " caustic photons (the same for both), measured as above on its own region";
        if (e)
            md << " (" << e->floor << " px on the floor): " << brilliantEdgeText(*e);
        else
            md << ": not measurable (no caustic region).";
        md << "\n";
    }
    if (ok("brilliant_pm_small") || ok("brilliant_pm_20k"))
        md << "\nPM blurs an edge over its k-NN radius, GPM cuts each group at its outline, so GPM "
              "can only be the sharper where that radius is wider than the beam's own penumbra "
              "(the light's image through the stone) and the pixel; docs/gpm.md (\"Edge "
              "sharpness against photon count\") measures where that holds, over photon counts "
              "and light sizes.\n";
    md << "\n## Figs. 5.12-5.14: other cuts, several stones\n\n| emerald (5.12) | pear (5.13) | "
          "several (5.14) |\n|---|---|---|\n| "
       << image("emerald_gpm") << " | " << image("pear_gpm") << " | " << image("several_gpm")
       << " |\n\n"
       << "The dissertation shows these as images only; ours are here for comparison by eye.\n\n";

    // Fig 6.1.
    md << "## Fig. 6.1: GPM's dark corners with few photons\n\n| GPM 10k | GPM 20k | PM 20k "
          "|\n|---|---|---|\n| "
       << image("corner_gpm_10k") << " | " << image("corner_gpm_20k") << " | "
       << image("corner_pm_20k") << " |\n\n";
    // The ratio over the whole band, and over 8 equal slices of it along x: their spread gives
    // the ratio's standard error (std / √8), so the finding compares ratios against that noise.
    struct Corner {
        double ratio = NAN, stdError = NAN;
    };
    std::map<std::string, Corner> cornerRatio;
    for (const char* id : {"corner_gpm_10k", "corner_gpm_20k", "corner_pm_20k"}) {
        if (!ok(id)) continue;
        const Image& im = by[id]->result.image;
        const SceneDesc& s = by[id]->desc;
        Vec2f l = projectToPixel(s.camera, im.width, im.height, {-0.6f, 0.0f, -1.0f});
        Vec2f r = projectToPixel(s.camera, im.width, im.height, {0.6f, 0.0f, -1.0f});
        int band = std::max(2, im.height / 64);
        auto ratio = [&](int x0, int x1) {
            Mask edgeBand = rectMask(im.width, im.height, x0, int(l.y) - band, x1, int(l.y) + band);
            Mask wall =
                rectMask(im.width, im.height, x0, int(l.y) - 6 * band, x1, int(l.y) - 4 * band);
            return meanLuminance(im, &edgeBand) / std::max(1e-12, meanLuminance(im, &wall));
        };
        const int slices = 8;
        double sum = 0, sum2 = 0;
        for (int k = 0; k < slices; ++k) {
            double v = ratio(int(l.x + (r.x - l.x) * k / slices),
                             int(l.x + (r.x - l.x) * (k + 1) / slices));
            sum += v, sum2 += v * v;
        }
        double var = std::max(0.0, (sum2 - sum * sum / slices) / (slices - 1));
        cornerRatio[id] = {ratio(int(l.x), int(r.x)), std::sqrt(var / slices)};
    }
    md << "Corner ratio: mean luminance in a band along the back-floor edge over a band of back "
          "wall just above it; ± its standard error from 8 slices of the bands along the edge. "
          "Two ratios differ when they are more than two combined standard errors "
          "apart.\n\n| run | corner ratio |\n|---|---|\n";
    for (auto& [id, v] : cornerRatio)
        md << "| " << id << " | " << f3(v.ratio) << " ± " << fmtNumber(v.stdError, 2) << " |\n";
    if (cornerRatio.size() == 3) {
        Corner g10 = cornerRatio["corner_gpm_10k"], g20 = cornerRatio["corner_gpm_20k"],
               p = cornerRatio["corner_pm_20k"];
        auto below = [](const Corner& a, const Corner& b) {
            return a.ratio + 2 * std::hypot(a.stdError, b.stdError) < b.ratio;
        };
        bool dark = below(g10, p), better = below(g10, g20), dark20 = below(g20, p);
        md << "\n- **Finding (dark corner edge with too few photons, less with more).** Corner "
              "ratio GPM 10k "
           << f3(g10.ratio) << " ± " << fmtNumber(g10.stdError, 2) << ", GPM 20k " << f3(g20.ratio)
           << " ± " << fmtNumber(g20.stdError, 2) << ", PM 20k " << f3(p.ratio) << " ± "
           << fmtNumber(p.stdError, 2) << " (GPM " << f3(g10.ratio / p.ratio) << "× and "
           << f3(g20.ratio / p.ratio) << "× PM's): "
           << (dark && better ? "agrees: GPM 10k's edge is darker than PM's, and 20k lifts it."
               : dark ? std::string("partly: GPM 10k's edge is darker than PM's, but 20k does not "
                                    "measurably lift it") +
                            (dark20 ? " (GPM 20k's is darker than PM's too)." : ".")
                      : "differs: GPM 10k's edge is not measurably darker than PM's.")
           << "\n";
    }

    // Table 5.1.
    md << "\n## Table 5.1: times (seconds)\n\nDissertation: Intel dual-core 2.66 GHz (2009). Ours: "
       << machine() << ", commit " << (a.commit.empty() ? std::string("not given") : a.commit)
       << ", at --scale " << fmtNumber(a.scale, 3)
       << (a.scale == 1.0 ? " (the dissertation's resolutions and photon counts)" : " (reduced)")
       << ".\n\n"
       << "| scene | method | cluster (diss.) | cluster (ours) | merge (diss.) | merge (ours) | "
          "photon pass (diss.) | photon pass (ours) | render (diss.) | render (ours) |\n"
       << "|---|---|---|---|---|---|---|---|---|---|\n";
    struct T51 {
        const char *scene, *method, *id, *c, *m, *p, *r;
    };
    for (const T51& t :
         {T51{"glass sphere", "PM", "sphere_pm", "-", "-", "18", "454"},
          T51{"glass sphere", "GPM", "sphere_gpm", "138.07", "302.77", "460.6", "919.2"},
          T51{"two-room box", "PM", "rooms_pm", "-", "-", "2", "272.1"},
          T51{"two-room box", "GPM", "rooms_gpm", "0.02", "-", "2.02", "126.6"},
          T51{"diamond", "PM", "brilliant_pm", "-", "-", "875.4", "547.7"},
          T51{"diamond", "GPM", "brilliant_gpm", "0.4", "-", "880.6", "592.4"}}) {
        bool has = ok(t.id);
        auto ph = [&](const char* k) { return has ? phase(*by[t.id], k) : std::string("-"); };
        md << "| " << t.scene << " | " << t.method << " | " << t.c << " | " << ph("cluster_s")
           << " | " << t.m << " | " << ph("merge_s") << " | " << t.p << " | " << ph("photon_pass_s")
           << " | " << t.r << " | " << ph("render_s") << " |\n";
    }

    // Every run.
    ResultTable all;
    all.headers = {"run",     "fig.",  "scene",           "integrator",
                   "size",    "spp",   "caustic photons", "global photons",
                   "total s", "status"};
    for (Run& r : runs)
        all.rows.push_back(
            {r.id, r.figure, r.scene, toString(r.desc.render.integrator),
             std::to_string(r.desc.render.width) + "x" + std::to_string(r.desc.render.height),
             std::to_string(r.desc.render.spp), std::to_string(r.desc.render.photons.caustic),
             std::to_string(r.desc.render.photons.global),
             r.result.ok ? fmtNumber(r.result.stats.number("phases", "total_s"), 4) : "-",
             r.result.ok ? (r.result.skipped ? "stored" : "rendered") : "not rendered"});
    md << "\n## Every run\n\n"
       << all.toMarkdown()
       << "\nFull-size EXR, PNG and stats of every run are in the output folder (" << a.outDir
       << ").\n";
    writeTextFile(results.string(), md.str());
    writeTextFile((fs::path(a.outDir) / "runs.csv").string(), all.toCsv());
    std::printf("wrote %s (images in %s)\n", results.c_str(), imgDir.c_str());
    return failures ? 1 : 0;
}

} // namespace

void addReproduceCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<ReproduceArgs>();
    CLI::App* cmd = app.add_subcommand(
        "reproduce",
        "Render the dissertation's experiments and write a results page with measurements");
    cmd->add_option("-o,--output", args->outDir, "output folder for the renders");
    cmd->add_option("--results", args->results, "results page path (default OUT/results.md)");
    cmd->add_option("--scenes", args->scenes, "folder of the dissertation scenes");
    cmd->add_option("--scale", args->scale, "resolution × F, photon counts × F² (default 1 = full)")
        ->check(CLI::Range(0.01, 4.0));
    cmd->add_option("--pt-spp", args->ptSpp, "spp of the path-traced renders (default 64)");
    cmd->add_option("--commit", args->commit,
                    "commit of the gpm binary that renders, named on the results page");
    cmd->add_option("--generator", args->generator,
                    "commit of the binary writing the page, when it rewrites stored renders made "
                    "by --commit");
    cmd->add_option("--threads", args->threads, "worker threads (0 = all cores)");
    cmd->add_option("--only", args->only, "render only these run ids (comma-separated)")
        ->delimiter(',');
    cmd->callback([args, &exitCode] { exitCode = runReproduce(*args); });
}

} // namespace gpm::cli
