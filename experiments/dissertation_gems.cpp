// The dissertation's gem experiments (figs. 5.9-5.14), its corner (fig. 6.1) and its times
// (table 5.1), as data.
#include "experiments/dissertation.h"

namespace gpm {
namespace {

// Measures of one PM/GPM pair of the brilliant: edge-normal widths over the floor part of PM's
// caustic region (the stone's own facets have the same sharp edges for both), raw and on the 3x3
// box mean, and with the facets in.
std::vector<MeasureSpec> edgeMeasures(const std::string& pm, const std::string& gpm) {
    return {
        measure("caustic_region", {}, pm, "all"),
        measure("caustic_region", {}, pm, "floor"),
        measure("edge_width_normal", {pm, gpm}, pm, "floor"),
        measure("edge_width_normal", {pm, gpm}, pm, "all"),
        measure("ratio", {gpm, pm}, "", "edge_normal.floor"),
        measure("ratio", {gpm, pm}, "", "edge_normal_box.floor"),
    };
}

ExpectedFinding edgeFinding(std::string title, std::string prefix, const std::string& pm,
                            const std::string& gpm) {
    auto w = [](const std::string& key, const std::string& run) {
        return "{" + key + "." + run + "}";
    };
    return expect(
        std::move(title),
        "PM blurs the caustic's edges, GPM keeps them sharp: GPM's edge-normal width on the floor "
        "is the narrower, beyond two combined standard errors, raw and on the 3x3 mean.",
        prefix + "Caustic edge width on the floor (edge-normal) PM " + w("edge_normal.floor", pm) +
            ", GPM " + w("edge_normal.floor", gpm) + "; on the 3x3 mean PM " +
            w("edge_normal_box.floor", pm) + ", GPM " + w("edge_normal_box.floor", gpm) +
            " (with the stone's facets in: PM " + w("edge_normal.all", pm) + ", GPM " +
            w("edge_normal.all", gpm) + "); GPM/PM " + w("edge_normal.floor_ratio", gpm) +
            ", 3x3 mean " + w("edge_normal_box.floor_ratio", gpm) + ".",
        {narrower("GPM's floor edge narrower than PM's", "edge_normal.floor." + gpm,
                  "edge_normal.floor." + pm),
         narrower("on the 3x3 mean", "edge_normal_box.floor." + gpm,
                  "edge_normal_box.floor." + pm)});
}

Experiment brilliant() {
    Experiment e{"brilliant",
                 "Figs. 5.9-5.11: the round brilliant",
                 {"brilliant_pm", "brilliant_gpm", "brilliant_pt", "brilliant_pm_20k",
                  "brilliant_gpm_20k", "brilliant_pm_small", "brilliant_gpm_small"},
                 {},
                 {}};
    for (auto [pm, gpm] : {std::pair{"brilliant_pm", "brilliant_gpm"},
                           std::pair{"brilliant_pm_20k", "brilliant_gpm_20k"},
                           std::pair{"brilliant_pm_small", "brilliant_gpm_small"}})
        for (MeasureSpec& m : edgeMeasures(pm, gpm)) e.measures.push_back(m);
    e.measures.push_back(measure("residual_noise",
                                 {"brilliant_pt", "brilliant_gpm", "brilliant_pm"}, "brilliant_pm",
                                 "all"));
    e.measures.push_back(measure("ratio", {"brilliant_pt", "brilliant_gpm"}, "", "noise"));

    auto variant = [](const std::string& pm, const std::string& gpm, const std::string& light,
                      const std::string& what) {
        return std::vector<PageSpec>{
            FigureSpec{{"{caption." + pm + "}", "{caption." + gpm + "}"}, {{pm, gpm}}},
            edgeFinding("PM blurry, GPM sharp, at {caustic_photons." + pm + "} caustic photons" +
                            light,
                        "The same scene with " + what + " and {caustic_photons." + pm +
                            "} caustic photons (the same for both), measured as above on its "
                            "own region ({region_px.floor." +
                            pm + "} px on the floor). ",
                        pm, gpm)};
    };
    e.page = {
        FigureSpec{{"PM (5.9)", "GPM (5.10)", "PT (5.11)"},
                   {{"brilliant_pm", "brilliant_gpm", "brilliant_pt"}}},
        TextSpec{"Caustic region: pixels where PM's caustic layer exceeds 5% of its 99.9th "
                 "percentile ({region_px.all.brilliant_pm} px); for the edge, the floor part of "
                 "it ({region_px.floor.brilliant_pm} px): the caustic layer also holds the "
                 "stone's own facets, whose sharp geometric edges are the same for both methods, "
                 "so the stone's projected triangles, grown 3 px, are left out "
                 "(`floorCausticRegion`). Edge: the edge-normal width as for the sphere, in both "
                 "renders (the same {caustic_photons.brilliant_pm} caustic photons each), and on "
                 "the layers' 3x3 box mean; GPM's is narrower when it is so beyond two combined "
                 "standard errors in both. The radial width is not used: it needs one focus "
                 "around a centroid, and this caustic has none."},
        edgeFinding("PM blurry, GPM sharp", "", "brilliant_pm", "brilliant_gpm"),
        expect("path tracing still noisy",
               "at a comparable effort path tracing leaves the caustic noisier than GPM.",
               "Pixel residual (RMS of luminance minus its 3x3 mean) in the caustic region: PT at "
               "{spp.brilliant_pt} spp {noise.brilliant_pt} ({noise_share.brilliant_pt%}% of its "
               "mean), GPM {noise.brilliant_gpm}, PM {noise.brilliant_pm}; PT/GPM "
               "{noise_ratio.brilliant_pt}. The residual also counts sharp detail (GPM's caustic "
               "edges), so it is only an upper bound on noise: it can show PT noisier than GPM, "
               "not GPM as noisy as PT.",
               {greater("PT's residual more than 1.25 × GPM's", "noise.brilliant_pt",
                        "noise.brilliant_gpm", 1.25)}),
    };
    for (auto& b : variant("brilliant_pm_20k", "brilliant_gpm_20k", "", "the dissertation's light"))
        e.page.push_back(b);
    for (auto& b : variant("brilliant_pm_small", "brilliant_gpm_small", ", 2 cm light",
                           "the area light shrunk to a 2 cm square (same place and power)"))
        e.page.push_back(b);
    e.page.push_back(TextSpec{
        "PM blurs an edge over its k-NN radius, GPM cuts each group at its outline, so GPM can "
        "only be the sharper where that radius is wider than the beam's own penumbra (the light's "
        "image through the stone) and the pixel; docs/gpm.md (\"Edge sharpness against photon "
        "count\") measures where that holds, over photon counts and light sizes."});
    return e;
}

Experiment cuts() {
    Experiment e{"cuts",
                 "Figs. 5.12-5.14: other cuts, several stones",
                 {"emerald_gpm", "pear_gpm", "several_gpm"},
                 {},
                 {}};
    e.page = {
        FigureSpec{{"emerald (5.12)", "pear (5.13)", "several (5.14)"},
                   {{"emerald_gpm", "pear_gpm", "several_gpm"}}},
        TextSpec{"The dissertation shows these as images only; ours are here for comparison by "
                 "eye."},
    };
    return e;
}

} // namespace

std::vector<Experiment> gemExperiments() {
    return {brilliant(), cuts()};
}

Experiment cornerExperiment() {
    const std::vector<std::string> runs = {"corner_gpm_10k", "corner_gpm_20k", "corner_pm_20k"};
    Experiment e{"corner",
                 "Fig. 6.1: GPM's dark corners with few photons",
                 runs,
                 {measure("corner_ratio", runs),
                  measure("ratio", {"corner_gpm_10k", "corner_pm_20k"}, "", "corner_ratio"),
                  measure("ratio", {"corner_gpm_20k", "corner_pm_20k"}, "", "corner_ratio")},
                 {}};
    ExpectedFinding dark = expect(
        "dark corner edge with too few photons, less with more",
        "with too few global photons GPM darkens the floor's edge in the corner, and more "
        "photons lift it.",
        "Corner ratio GPM 10k {corner_ratio.corner_gpm_10k±}, GPM 20k "
        "{corner_ratio.corner_gpm_20k±}, PM 20k {corner_ratio.corner_pm_20k±} (GPM "
        "{corner_ratio_ratio.corner_gpm_10k}× and {corner_ratio_ratio.corner_gpm_20k}× PM's).",
        {narrower("GPM 10k's edge darker than PM's", "corner_ratio.corner_gpm_10k",
                  "corner_ratio.corner_pm_20k"),
         narrower("20k lifts it: GPM 10k's edge darker than GPM 20k's",
                  "corner_ratio.corner_gpm_10k", "corner_ratio.corner_gpm_20k")});
    dark.context = {narrower("GPM 20k's edge darker than PM's", "corner_ratio.corner_gpm_20k",
                             "corner_ratio.corner_pm_20k")};
    e.page = {
        FigureSpec{{"GPM 10k", "GPM 20k", "PM 20k"}, {runs}},
        TextSpec{"Corner ratio: mean luminance in a band along the back-floor edge over a band of "
                 "back wall just above it; ± its standard error from 8 slices of the bands along "
                 "the edge. Two ratios differ when they are more than two combined standard "
                 "errors apart."},
        TableSpec{{"run", "corner ratio"},
                  {"$run", "{corner_ratio.$run±}"},
                  {{runs[0], {}}, {runs[1], {}}, {runs[2], {}}},
                  true},
        dark,
    };
    return e;
}

Experiment table51Experiment() {
    const std::vector<std::string> runs = {"sphere_pm", "sphere_gpm",   "rooms_pm",
                                           "rooms_gpm", "brilliant_pm", "brilliant_gpm"};
    Experiment e{"table_5_1", "Table 5.1: times (seconds)", runs, {}, {}};
    for (const char* k : {"cluster_s", "merge_s", "photon_pass_s", "render_s"})
        e.measures.push_back(measure("stat", runs, "", std::string("phases.") + k));
    e.page = {
        TextSpec{"Dissertation: Intel dual-core 2.66 GHz (2009). Ours: {machine}, commit "
                 "{commit}, at --scale {scale}{scale_note}."},
        TableSpec{{"scene", "method", "cluster (diss.)", "cluster (ours)", "merge (diss.)",
                   "merge (ours)", "photon pass (diss.)", "photon pass (ours)", "render (diss.)",
                   "render (ours)"},
                  {"$1", "$2", "$3", "{cluster_s.$run:4}", "$4", "{merge_s.$run:4}", "$5",
                   "{photon_pass_s.$run:4}", "$6", "{render_s.$run:4}"},
                  {{"sphere_pm", {"glass sphere", "PM", "-", "-", "18", "454"}},
                   {"sphere_gpm", {"glass sphere", "GPM", "138.07", "302.77", "460.6", "919.2"}},
                   {"rooms_pm", {"two-room box", "PM", "-", "-", "2", "272.1"}},
                   {"rooms_gpm", {"two-room box", "GPM", "0.02", "-", "2.02", "126.6"}},
                   {"brilliant_pm", {"diamond", "PM", "-", "-", "875.4", "547.7"}},
                   {"brilliant_gpm", {"diamond", "GPM", "0.4", "-", "880.6", "592.4"}}},
                  false},
    };
    return e;
}

} // namespace gpm
