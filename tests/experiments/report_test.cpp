// Report helpers: plot writers (SVG text, PNG pixels), tables, output completeness, UV sphere.
#include "engine/output/output.h"
#include "engine/render.h"
#include "experiments/curves.h"
#include "experiments/image_metrics.h"
#include "experiments/plot.h"
#include "experiments/run_check.h"
#include "experiments/table.h"
#include "experiments/uv_sphere.h"
#include "sceneformat/parser.h"

#include <OpenImageIO/imagebuf.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

using namespace gpm;
namespace fs = std::filesystem;

namespace {
fs::path reportDir(const std::string& name) {
    fs::path p =
        fs::temp_directory_path() / ("gpm_analysis_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}
} // namespace

TEST(Plot, SvgHasOnePolylinePerSeriesWithEveryFinitePoint) {
    std::vector<PlotSeries> s = {{"pt", {1, 2, 4}, {0.5, 0.25, 0.125}},
                                 {"pm", {1, 10}, {0.1, std::nan("")}}};
    PlotOptions o;
    o.logX = o.logY = true;
    std::string svg = plotSvg(s, o);
    std::regex poly("<polyline class=\"series\" data-name=\"([a-z]+)\"[^>]*points=\"([^\"]*)\"");
    std::vector<std::pair<std::string, int>> found;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), poly); it != std::sregex_iterator();
         ++it) {
        std::string pts = (*it)[2];
        found.push_back({(*it)[1], int(std::count(pts.begin(), pts.end(), ','))});
    }
    ASSERT_EQ(found.size(), 2u);
    EXPECT_EQ(found[0], std::make_pair(std::string("pt"), 3));
    EXPECT_EQ(found[1], std::make_pair(std::string("pm"), 1)); // NaN left out
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST(Plot, LogRangeCoversDecadesOfPositiveValues) {
    std::vector<PlotSeries> s = {{"a", {0.01, -1, 100}, {1, 1, 1}}};
    PlotRange r = plotRange(s, true, true);
    EXPECT_LT(r.lo, -2.0);
    EXPECT_GT(r.hi, 2.0);
    EXPECT_LT(r.hi, 2.5);
}

TEST(Plot, PngHasTheSizeAndTheSeriesColour) {
    fs::path d = reportDir("plot");
    std::vector<PlotSeries> s = {{"x", {0, 1}, {0, 1}}};
    PlotOptions o;
    o.width = 300;
    o.height = 200;
    std::string path = (d / "p.png").string();
    writePlotPng(path, s, o);
    OIIO::ImageBuf buf(path);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::UINT8));
    EXPECT_EQ(buf.spec().width, 300);
    EXPECT_EQ(buf.spec().height, 200);
    unsigned char c[3];
    plotColour(0, c);
    int hits = 0;
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 300; ++x) {
            float p[3];
            buf.getpixel(x, y, p, 3);
            if (std::abs(p[0] * 255 - c[0]) < 2 && std::abs(p[1] * 255 - c[1]) < 2 &&
                std::abs(p[2] * 255 - c[2]) < 2)
                ++hits;
        }
    EXPECT_GT(hits, 100); // the diagonal line, 2 px wide, across the frame
    fs::remove_all(d);
}

TEST(Table, MarkdownAndCsvQuoteSpecialCells) {
    ResultTable t;
    t.headers = {"name", "value"};
    t.rows = {{"a,b", "1"}, {"say \"hi\"", "x|y"}, {"short"}};
    EXPECT_EQ(t.toCsv(), "name,value\n\"a,b\",1\n\"say \"\"hi\"\"\",x|y\nshort,\n");
    EXPECT_EQ(t.toMarkdown(),
              "| name | value |\n|---|---|\n| a,b | 1 |\n| say \"hi\" | x\\|y |\n| short |  |\n");
    EXPECT_EQ(fmtNumber(std::nan("")), "-");
    EXPECT_EQ(fmtNumber(0.123456, 3), "0.123");
}

TEST(UvSphere, TriangleCountAndOutwardWindingAfterLoading) {
    EXPECT_EQ(uvSphereTriangleCount(128, 128), 32512u);
    fs::path d = reportDir("uv");
    writeUvSpherePly((d / "s.ply").string(), 16, 12, 0.5f);
    std::ofstream(d / "s.yaml")
        << "version: 1\nrender: {integrator: pt}\nmaterials: {g: {type: dielectric, ior: 1.5}}\n"
           "lights: [{type: point, position: [0, 3, 0]}]\n"
           "objects: [{type: mesh, file: s.ply, material: g}]\n";
    SceneParseResult r = parseSceneFile((d / "s.yaml").string());
    ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].format());
    const MeshData& m = *r.scene->objects[0].mesh;
    EXPECT_EQ(m.triangleCount(), uvSphereTriangleCount(16, 12));
    // Signed volume (divergence theorem) is positive for outward faces and near 4/3 π r³.
    double vol = 0;
    for (auto& t : m.triangles) {
        Vec3f a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
        vol += (a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) +
                a.z * (b.x * c.y - b.y * c.x)) /
               6.0;
    }
    EXPECT_GT(vol, 0.9 * 4.0 / 3.0 * M_PI * 0.125);
    EXPECT_LT(vol, 4.0 / 3.0 * M_PI * 0.125);
    fs::remove_all(d);
}

TEST(RunCheck, CompleteOnlyWithMatchingHashSizeAndReadableFiles) {
    fs::path d = reportDir("runcheck");
    SceneParseResult r = parseSceneText("version: 1\nrender: {integrator: pt, width: 8, height: "
                                        "6}\nlights: [{type: point, position: [0, 3, 0]}]\n",
                                        "t.yaml", d.string());
    ASSERT_TRUE(r.ok());
    SceneDesc s = *r.scene;
    std::string h = sceneHash(s);
    RenderResult res;
    res.image = Image(8, 6);
    res.stats.set(kSceneHashSection, kSceneHashKey, h);
    std::string why;
    EXPECT_FALSE(outputsComplete(d.string(), "a", h, 8, 6, &why));
    writeOutputs(res, s, d.string(), "a");
    EXPECT_TRUE(outputsComplete(d.string(), "a", h, 8, 6, &why)) << why;
    EXPECT_FALSE(outputsComplete(d.string(), "a", h, 8, 7, &why));
    SceneDesc s2 = s;
    s2.render.spp = 99;
    EXPECT_NE(sceneHash(s2), h);
    EXPECT_FALSE(outputsComplete(d.string(), "a", sceneHash(s2), 8, 6, &why));
    std::ofstream(d / "a.stats.json") << "{ truncated";
    EXPECT_FALSE(outputsComplete(d.string(), "a", h, 8, 6, &why));
    fs::remove_all(d);
}

TEST(Curves, TimeToReachInterpolatesInLogLog) {
    // error = 1/sqrt(t): reaches 0.25 at t = 16, between samples 4 and 64.
    ErrorCurve c{{1, 4, 64}, {1, 0.5, 0.125}};
    auto t = timeToReach(c, 0.25, 0.0);
    ASSERT_TRUE(t.has_value());
    EXPECT_NEAR(*t, 16.0, 1e-9);
    EXPECT_NEAR(*timeToReach(c, 2.0, 0.0), 1.0, 1e-12);
    EXPECT_FALSE(timeToReach(c, 0.1, 0.0).has_value());
    EXPECT_NEAR(*errorAt(c, 16), 0.25, 1e-9);
    EXPECT_FALSE(errorAt(c, 100).has_value());
}

TEST(Curves, CrossoverOfAFastStartAndAFastConvergence) {
    // a = 0.1 flat (a biased method), b = 1/t (unbiased): b overtakes a at t = 10.
    ErrorCurve a{{1, 100}, {0.1, 0.1}}, b{{1, 2, 5, 20, 100}, {1, 0.5, 0.2, 0.05, 0.01}};
    auto x = crossovers(a, b);
    ASSERT_EQ(x.size(), 1u);
    EXPECT_NEAR(x[0].time, 10.0, 1e-6);
    EXPECT_FALSE(x[0].aBecomesBetter);
    auto y = crossovers(b, a);
    ASSERT_EQ(y.size(), 1u);
    EXPECT_TRUE(y[0].aBecomesBetter);
}

TEST(Noise, BoxResidualOfWhiteNoiseIsSigmaTimesSqrtEightNinths) {
    Image flat(64, 64);
    for (auto& p : flat.pixels) p = Vec3f(0.5f);
    EXPECT_NEAR(boxResidualNoise(flat), 0.0, 1e-9);
    Image noisy = flat;
    uint64_t s = 12345;
    const double sigma = 0.1;
    for (auto& p : noisy.pixels) {
        // Uniform noise of standard deviation sigma: width sigma·√12.
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        double u = double(s >> 11) / double(1ull << 53) - 0.5;
        p = Vec3f(float(0.5 + u * sigma * std::sqrt(12.0)));
    }
    // Residual of i.i.d. noise: variance σ²(1 − 2/9 + 1/9) = σ²·8/9.
    EXPECT_NEAR(boxResidualNoise(noisy), sigma * std::sqrt(8.0 / 9.0), 0.006);
}
