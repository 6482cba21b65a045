// IOR presets against published refractive indices at the F (486.1), D (589.3) and C (656.3 nm)
// lines, and the preset table's API.
#include "sceneformat/ior_presets.h"

#include <gtest/gtest.h>

using namespace gpm;

namespace {
double n(const char* preset, double nm) {
    return iorPreset(preset)->eval(nm);
}
// Bruton-Goldschmidt (gemmological) dispersion: n(430.8 nm) − n(686.7 nm).
double bg(const char* preset) {
    return n(preset, 430.8) - n(preset, 686.7);
}
} // namespace

TEST(IorPresets, AllNamesResolveAndCarryTheirName) {
    auto names = iorPresetNames();
    for (const char* want : {"diamond", "sapphire", "cubic_zirconia", "moissanite", "bk7",
                             "fused_silica", "water", "glass"})
        EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
    for (auto& name : names) {
        auto d = iorPreset(name);
        ASSERT_TRUE(d) << name;
        EXPECT_EQ(d->preset, name);
        EXPECT_FALSE(iorPresetSource(name).empty()) << name;
        // Normal dispersion over the visible range: n falls with wavelength.
        if (d->dispersive()) {
            EXPECT_GT(d->eval(400), d->eval(700)) << name;
        }
    }
    EXPECT_FALSE(iorPreset("unobtainium"));
}

TEST(IorPresets, DiamondMatchesTheNotes) {
    // gpm-notes: n(486.1) = 2.4355, n(589.3) = 2.4173, n(656.3) = 2.4099, B-G dispersion 0.044.
    EXPECT_NEAR(n("diamond", 486.1), 2.4355, 1e-4);
    EXPECT_NEAR(n("diamond", 589.3), 2.4173, 1e-4);
    EXPECT_NEAR(n("diamond", 656.3), 2.4099, 1e-4);
    EXPECT_NEAR(bg("diamond"), 0.044, 0.001);
    EXPECT_TRUE(iorPreset("diamond")->dispersive());
}

TEST(IorPresets, Bk7MatchesSchott) {
    // Schott N-BK7: nF = 1.52238, nd(587.6) = 1.51680, nC = 1.51432.
    EXPECT_NEAR(n("bk7", 486.13), 1.52238, 1e-4);
    EXPECT_NEAR(n("bk7", 587.56), 1.51680, 1e-4);
    EXPECT_NEAR(n("bk7", 656.27), 1.51432, 1e-4);
}

TEST(IorPresets, FusedSilicaMatchesMalitson) {
    // Malitson 1965: nF = 1.4632, nD = 1.4585, nC = 1.4564.
    EXPECT_NEAR(n("fused_silica", 486.1), 1.4632, 2e-4);
    EXPECT_NEAR(n("fused_silica", 589.3), 1.4585, 2e-4);
    EXPECT_NEAR(n("fused_silica", 656.3), 1.4564, 2e-4);
}

TEST(IorPresets, WaterAt20C) {
    // Handbook values at 20 °C: nF = 1.3371, nD = 1.3330, nC = 1.3311.
    EXPECT_NEAR(n("water", 486.1), 1.3371, 5e-4);
    EXPECT_NEAR(n("water", 589.3), 1.3330, 5e-4);
    EXPECT_NEAR(n("water", 656.3), 1.3311, 5e-4);
}

TEST(IorPresets, GemstonesMatchGemmologicalTables) {
    // Sapphire (ordinary ray): nD = 1.768, B-G 0.018 (Malitson & Dodge: nF 1.7756, nC 1.7649).
    EXPECT_NEAR(n("sapphire", 589.3), 1.768, 1e-3);
    EXPECT_NEAR(n("sapphire", 486.1), 1.7756, 1e-3);
    EXPECT_NEAR(n("sapphire", 656.3), 1.7649, 1e-3);
    EXPECT_NEAR(bg("sapphire"), 0.018, 0.002);
    // Cubic zirconia: nD 2.15-2.18, B-G 0.058-0.066.
    EXPECT_GE(n("cubic_zirconia", 589.3), 2.15);
    EXPECT_LE(n("cubic_zirconia", 589.3), 2.18);
    EXPECT_NEAR(bg("cubic_zirconia"), 0.062, 0.004);
    // Moissanite (ordinary ray): nD ≈ 2.65, B-G 0.104 (Shaffer's fit gives 0.111).
    EXPECT_NEAR(n("moissanite", 589.3), 2.65, 0.012);
    EXPECT_NEAR(bg("moissanite"), 0.104, 0.01);
    // Glass is the constant 1.5: not dispersive.
    EXPECT_FALSE(iorPreset("glass")->dispersive());
    EXPECT_DOUBLE_EQ(n("glass", 450), 1.5);
}
