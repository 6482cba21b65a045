// The dissertation's experiments: figures 5.1-5.14, 6.1 and table 5.1. Every run is one of the
// scenes in scenes/dissertation/ with a few overrides; the findings are the dissertation's claims,
// each checked by comparisons of measured values (experiments/measures.h names the measures).
#include "experiments/dissertation.h"

namespace gpm {
namespace {

using K = IntegratorKind;

SceneOverrides integ(K k) {
    SceneOverrides o;
    o.integrator = k;
    return o;
}
SceneOverrides gpmValid(float v) {
    SceneOverrides o = integ(K::Gpm);
    o.validFraction = v, o.causticAov = true;
    return o;
}
SceneOverrides photon(K k) {
    SceneOverrides o = integ(k);
    o.causticAov = true;
    return o;
}
SceneOverrides noPointLight(K k) {
    SceneOverrides o = integ(k);
    o.withoutPointLights = true;
    return o;
}
SceneOverrides pathTraced() {
    SceneOverrides o = integ(K::Pt);
    o.ptSpp = true;
    return o;
}
SceneOverrides corner(K k, uint64_t global) {
    SceneOverrides o = integ(k);
    o.globalPhotons = global;
    return o;
}
// The brilliant at fewer caustic photons (× scale²), optionally under a smaller square light:
// GPM's edge shows only where PM's k-NN radius is wider than the beams' penumbrae
// (docs/gpm.md, "Edge sharpness against photon count").
SceneOverrides brilliantVariant(K k, uint64_t caustic, float lightSize) {
    SceneOverrides o = photon(k);
    o.causticPhotons = caustic;
    if (lightSize > 0) o.areaLightSize = lightSize;
    return o;
}

std::vector<RunSpec> runs() {
    const std::string sph = "fig5_1_glass_sphere.yaml", rooms = "fig5_7_two_rooms.yaml",
                      dia = "fig5_9_brilliant.yaml", cor = "fig6_1_corner.yaml";
    return {
        {"sphere_gpm_unmerged", sph, "5.1", "GPM before merging", gpmValid(0.0001f)},
        {"sphere_gpm_15", sph, "5.2", "GPM, valid_fraction 0.2 (the dissertation's 15% stop)",
         gpmValid(0.2f)},
        // 85.3 % valid at 25 % reduced, 88.2 % at 30 % (LOD curve)
        {"sphere_gpm_30", sph, "5.3", "GPM, valid_fraction 0.87 (the dissertation's 30% stop)",
         gpmValid(0.87f)},
        {"sphere_pm", sph, "5.4", "standard photon mapping", photon(K::Pm)},
        {"sphere_gpm", sph, "5.5", "GPM to 90% valid photons (the LOD curve's end)",
         gpmValid(0.9f)},
        {"bunny_gpm", "fig5_6_bunny.yaml", "5.6", "glass bunny, GPM", gpmValid(0.9f)},
        {"rooms_pm", rooms, "5.7", "two rooms, PM, N = 500", integ(K::Pm)},
        {"rooms_gpm", rooms, "5.8", "two rooms, GPM, N = 500", integ(K::Gpm)},
        {"rooms_pm_leak", rooms, "5.7", "PM without the right room's light", noPointLight(K::Pm)},
        {"rooms_gpm_leak", rooms, "5.8", "GPM without the right room's light",
         noPointLight(K::Gpm)},
        {"rooms_pt_leak", rooms, "5.8", "PT without the right room's light", noPointLight(K::Pt)},
        {"brilliant_pm", dia, "5.9", "round brilliant, PM", photon(K::Pm)},
        {"brilliant_gpm", dia, "5.10", "round brilliant, GPM", photon(K::Gpm)},
        {"brilliant_pt", dia, "5.11", "round brilliant, PT", pathTraced()},
        {"brilliant_pm_20k", dia, "5.9", "round brilliant, PM, fewer caustic photons",
         brilliantVariant(K::Pm, 20000, 0)},
        {"brilliant_gpm_20k", dia, "5.10", "round brilliant, GPM, fewer caustic photons",
         brilliantVariant(K::Gpm, 20000, 0)},
        {"brilliant_pm_small", dia, "5.9", "round brilliant, PM, 2 cm light, fewer photons",
         brilliantVariant(K::Pm, 50000, 0.02f)},
        {"brilliant_gpm_small", dia, "5.10", "round brilliant, GPM, 2 cm light, fewer photons",
         brilliantVariant(K::Gpm, 50000, 0.02f)},
        {"emerald_gpm", "fig5_12_emerald.yaml", "5.12", "emerald cut, GPM", integ(K::Gpm)},
        {"pear_gpm", "fig5_13_pear.yaml", "5.13", "pear cut, GPM", integ(K::Gpm)},
        {"several_gpm", "fig5_14_several.yaml", "5.14", "several diamonds, GPM", integ(K::Gpm)},
        {"corner_gpm_10k", cor, "6.1", "corner, GPM, 10k global photons", corner(K::Gpm, 10000)},
        {"corner_gpm_20k", cor, "6.1", "corner, GPM, 20k global photons", corner(K::Gpm, 20000)},
        {"corner_pm_20k", cor, "6.1", "corner, PM, 20k global photons", corner(K::Pm, 20000)},
    };
}

Experiment sphere() {
    const std::vector<std::string> all = {"sphere_gpm_unmerged", "sphere_gpm_15", "sphere_gpm_30",
                                          "sphere_gpm", "sphere_pm"},
                                   gpm = {"sphere_gpm_unmerged", "sphere_gpm_15", "sphere_gpm_30",
                                          "sphere_gpm"};
    Experiment e{"sphere", "Figs. 5.1-5.4: the glass sphere (32,512 faces)", all, {}, {}};
    e.measures = {
        measure("caustic_region", {}, "sphere_pm", "focus"),
        measure("caustic_energy", all, "sphere_pm", "focus"),
        measure("edge_width_radial", all, "sphere_pm", "focus"),
        measure("edge_width_normal", all, "sphere_pm", "focus"),
        measure("stat", all, "", "grouping.caustic_reduced_vertex_share"),
        measure("stat", all, "", "grouping.caustic_valid_photon_share"),
        measure("stat", all, "", "grouping.caustic_dropped_flux_share"),
        // The dissertation stops at 15% and 30% reduced vertices; ours stop at a valid-photon
        // fraction, so findings judge the render that reached the share nearest 30%.
        measure("nearest", gpm, "near30", "caustic_reduced_vertex_share", 30),
        measure("first_energy_match", gpm, "first_match", "caustic_reduced_vertex_share", 0.2),
    };
    std::vector<std::pair<std::string, std::vector<std::string>>> rows;
    for (auto& id : all) rows.push_back({id, {}});
    auto reduced = [](const std::string& id) {
        return id + " ({caustic_reduced_vertex_share." + id + "}% reduced)";
    };
    std::vector<Comparison> radial;
    for (std::string v : {"raw", "box", "moved1", "moved2", "moved3", "moved4"})
        radial.push_back(narrower("{near30}'s radial width (" + v + ") narrower than PM's",
                                  "edge_radial.@near30." + v, "edge_radial.sphere_pm." + v));
    ExpectedFinding at30 =
        expect("5.3: at 30% reduced the caustic matches PM",
               "at 30% reduced vertices GPM's caustic has PM's energy.",
               "At {caustic_reduced_vertex_share.@near30}% reduced ({near30}) it has "
               "{caustic_energy.@near30%}% of PM's.",
               {between("{near30}'s caustic energy within 20% of PM's", "caustic_energy.@near30",
                        0.8, 1.2)});
    at30.preconditions = {between("{near30} stopped within 5 points of 30% reduced",
                                  "caustic_reduced_vertex_share.@near30", 25, 35)};
    e.page = {
        FigureSpec{{"fig. 5.1", "fig. 5.2", "fig. 5.3", "fig. 5.5", "fig. 5.4"}, {all}},
        TableSpec{{"fig.", "run", "id", "reduced vertices %", "valid photons %",
                   "caustic energy vs PM", "caustic edge px (radial)",
                   "caustic edge px (edge-normal)"},
                  {"{figure.$run}", "{caption.$run}", "$run", "{caustic_reduced_vertex_share.$run}",
                   "{caustic_valid_photon_share.$run}", "{caustic_energy.$run}",
                   "{edge_radial.$run}", "{edge_normal.focus.$run}"},
                  rows,
                  true},
        TextSpec{
            "Caustic region: the focus under the sphere, i.e. the largest connected part of the "
            "pixels where PM's caustic layer exceeds 5% of its 99.9th percentile "
            "({region_px.focus.sphere_pm} px). Caustic energy: mean of the caustic layer over that "
            "region, relative to PM. Edge: median 10-90% width of the caustic layer along 64 "
            "radial lines from the region's centroid, ± the standard error of that median from "
            "the lines' spread; measured also on the layer's 3x3 box mean and from the centroid "
            "moved 2 px along x and y (the range shown). Two widths differ when they are more "
            "than two combined standard errors apart in all six measurements. Edge-normal: the "
            "median 10-90% width of the caustic layer measured across each of its edges within "
            "the region, along the local gradient (edge pixels: Sobel gradient maxima in its top "
            "5% or above half the strongest, 2 px apart, steps of at least 10% of the region's "
            "99th percentile that keep to their side for 1.5 px beyond each crossing, so hot "
            "pixels do not count; `edgeNormalWidth` in experiments/image_metrics.h), ± a "
            "bootstrap standard error of that median (a lower bound: edge pixels on one beam are "
            "not independent); it needs no centre. Two differ when more than two combined "
            "standard errors apart."},
        TextSpec{"GPM's caustic energy relative to PM at the reduced vertex share each render "
                 "reached: {caustic_reduced_vertex_share.sphere_gpm_unmerged}% → "
                 "{caustic_energy.sphere_gpm_unmerged%}%, {caustic_reduced_vertex_share."
                 "sphere_gpm_15}% → {caustic_energy.sphere_gpm_15%}%, "
                 "{caustic_reduced_vertex_share.sphere_gpm_30}% → "
                 "{caustic_energy.sphere_gpm_30%}%, {caustic_reduced_vertex_share.sphere_gpm}% → "
                 "{caustic_energy.sphere_gpm%}%. The render nearest the dissertation's 30% stop: "
                 "{near30}; the least merged within 20% of PM's energy: {first_match}."},
        expect("5.1: no caustic before merging",
               "before merging, the grouped map loses most of the caustic.",
               "Unmerged GPM keeps {caustic_energy.sphere_gpm_unmerged%}% of PM's caustic energy.",
               {below("unmerged GPM's caustic energy below half PM's",
                      "caustic_energy.sphere_gpm_unmerged", 0.5)},
               "Our noise fallback (noise photons joining a valid neighbour group, docs/gpm.md) "
               "keeps the caustic the dissertation lost; the dropped flux share is "
               "{caustic_dropped_flux_share.sphere_gpm_unmerged}%."),
        expect("5.2: the caustic appears by the 15% stop",
               "merging to 15% reduced vertices brings the caustic back.",
               "The {caustic_reduced_vertex_share.sphere_gpm_15}% stop has "
               "{caustic_energy.sphere_gpm_15%}% of PM's caustic energy, from "
               "{caustic_energy.sphere_gpm_unmerged%}% unmerged.",
               {above("the 15% stop's caustic energy above a quarter of PM's",
                      "caustic_energy.sphere_gpm_15", 0.25)}),
        at30,
        expect("5.3 vs 5.4: sharper edge than PM (radial width)",
               "GPM's caustic edge is sharper than PM's.",
               "Caustic edge width PM {edge_radial.sphere_pm}, " + reduced("sphere_gpm_30") +
                   " {edge_radial.sphere_gpm_30}, " + reduced("sphere_gpm") +
                   " {edge_radial.sphere_gpm}; judged on {near30} ({edge_radial.@near30}), the "
                   "render nearest the dissertation's 30% stop.",
               radial,
               "A comparison counts only when it comes out the same in all six measurements."),
        expect("5.3 vs 5.4: sharper edge than PM (edge-normal width)",
               "GPM's caustic edge is sharper than PM's.",
               "Edge-normal width PM {edge_normal.focus.sphere_pm}, sphere_gpm_30 "
               "{edge_normal.focus.sphere_gpm_30}, sphere_gpm {edge_normal.focus.sphere_gpm}.",
               {narrower("{near30}'s edge-normal width narrower than PM's",
                         "edge_normal.focus.@near30", "edge_normal.focus.sphere_pm")}),
    };
    return e;
}

Experiment lod() {
    Experiment e{"lod",
                 "Figs. 5.5-5.6: valid photons against reduced vertices",
                 {"sphere_gpm", "bunny_gpm"},
                 {measure("lod_curve", {"sphere_gpm", "bunny_gpm"})},
                 {}};
    auto item = [](const std::string& id, const std::string& label, const std::string& diss) {
        return label + ": {lod_rounds." + id + "} rounds, {lod_valid." + id +
               "}% valid at {lod_reduced." + id +
               "}% reduced; 90% valid first reached at {lod_reduced_at_90." + id +
               "}% reduced. Dissertation: converges near " + diss + "% reduced, 90% valid.";
    };
    e.page = {
        ListSpec{
            {item("sphere_gpm", "glass sphere", "30"), item("bunny_gpm", "glass bunny", "50")}},
        PlotSpec{"lod_curves",
                 "LOD curve: valid photons vs reduced vertices",
                 "reduced vertices (%)",
                 "valid photons (%)",
                 {{"lod.sphere_gpm", "glass sphere"}, {"lod.bunny_gpm", "glass bunny"}}},
        FigureSpec{{"LOD curves", "glass bunny, GPM"}, {{"plot:lod_curves", "bunny_gpm"}}},
    };
    return e;
}

Experiment leak() {
    const std::vector<std::string> leakRuns = {"rooms_gpm_leak", "rooms_pm_leak", "rooms_pt_leak"};
    Experiment e{"leak",
                 "Figs. 5.7-5.8: light leakage through a zero-thickness wall",
                 {"rooms_pm", "rooms_gpm", "rooms_pm_leak", "rooms_gpm_leak", "rooms_pt_leak"},
                 {measure("leak", leakRuns)},
                 {}};
    e.page = {
        FigureSpec{{"PM", "GPM"}, {{"rooms_pm", "rooms_gpm"}, {"rooms_pm_leak", "rooms_gpm_leak"}}},
        TextSpec{"Leak: mean luminance of the right room (no light of its own in these renders) "
                 "over the left room's."},
        TableSpec{{"method", "leak (right/left)"},
                  {"$run", "{leak.$run}"},
                  {{leakRuns[0], {}}, {leakRuns[1], {}}, {leakRuns[2], {}}},
                  true},
        expect(
            "PM leaks, GPM does not",
            "PM's density estimate gathers photons through a zero-thickness wall, GPM's "
            "groups stop at it.",
            "PM's right room gets {leak.rooms_pm_leak} of the left room's brightness, GPM's "
            "{leak.rooms_gpm_leak}, path tracing's (no leak possible) {leak.rooms_pt_leak}.",
            {less("GPM's leak below half PM's", "leak.rooms_gpm_leak", "leak.rooms_pm_leak", 0.5)}),
    };
    return e;
}

} // namespace

ExperimentSuite dissertationSuite() {
    ExperimentSuite s{
        "The dissertation's experiments, reproduced", runs(), {sphere(), lod(), leak()}};
    for (Experiment& e : gemExperiments()) s.experiments.push_back(std::move(e));
    s.experiments.push_back(cornerExperiment());
    s.experiments.push_back(table51Experiment());
    return s;
}

} // namespace gpm
