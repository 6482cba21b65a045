// Experiments and studies run in-process at tiny scale (small images, few photons, fixed seeds):
// the dissertation suite's data, its leak experiment, a small suite of our own whose findings
// must come out one way, and a study; each checked on the report model and the files written.
#include "experiments/dissertation.h"
#include "experiments/reproduce.h"
#include "experiments/study.h"
#include "tests/experiments/tiny_scene.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace gpm;
namespace fs = std::filesystem;

namespace {

const std::string kTinyScene = test::tinyScene(
    "{integrator: pt, width: 24, height: 24, spp: 2, threads: 2, photons: {caustic: 3000, "
    "global: 1000}}");

const ReportSection* section(const Report& r, const std::string& title) {
    for (auto& s : r.sections)
        if (s.title == title) return &s;
    return nullptr;
}

template <class T> std::vector<const T*> blocks(const ReportSection& s) {
    std::vector<const T*> out;
    for (auto& b : s.blocks)
        if (auto* t = std::get_if<T>(&b)) out.push_back(t);
    return out;
}

} // namespace

// Every run an experiment names exists, every measure is in the table, every row and figure is
// a run: a typo in the data would otherwise only show as "-" on the page.
TEST(DissertationSuite, ExperimentsNameKnownRunsAndMeasures) {
    ExperimentSuite s = dissertationSuite();
    std::set<std::string> ids, measures;
    for (auto& r : s.runs) EXPECT_TRUE(ids.insert(r.id).second) << "duplicate run " << r.id;
    for (auto& m : measureNames()) measures.insert(m);
    EXPECT_EQ(s.runs.size(), 24u);
    size_t findings = 0;
    for (const Experiment& e : s.experiments) {
        EXPECT_FALSE(e.runs.empty()) << e.id;
        for (auto& id : e.runs) EXPECT_TRUE(ids.count(id)) << e.id << ": " << id;
        for (auto& m : e.measures) {
            EXPECT_TRUE(measures.count(m.measure)) << e.id << ": " << m.measure;
            for (auto& id : m.runs) EXPECT_TRUE(ids.count(id)) << e.id << ": " << id;
            if (!m.reference.empty() && m.measure != "nearest" &&
                m.measure != "first_energy_match") {
                EXPECT_TRUE(ids.count(m.reference)) << e.id << ": " << m.reference;
            }
        }
        for (auto& p : e.page) {
            if (auto* t = std::get_if<TableSpec>(&p)) {
                for (auto& [run, args] : t->rows) {
                    EXPECT_TRUE(ids.count(run)) << e.id << ": " << run;
                }
            }
            if (auto* f = std::get_if<FigureSpec>(&p)) {
                for (auto& row : f->rows)
                    for (auto& id : row) {
                        EXPECT_TRUE(ids.count(id) || id.rfind("plot:", 0) == 0)
                            << e.id << ": " << id;
                    }
            }
            if (std::holds_alternative<ExpectedFinding>(p)) ++findings;
        }
    }
    EXPECT_EQ(findings, 11u);
}

TEST(DissertationSuite, OverridesEditTheSceneAsDescribed) {
    ExperimentSuite s = dissertationSuite();
    SceneDesc d;
    d.lights.resize(2);
    d.lights[0].type = LightType::Point;
    d.lights[1].type = LightType::Area;
    SceneDesc leak = d;
    s.run("rooms_gpm_leak")->overrides.apply(leak, 64);
    ASSERT_EQ(leak.lights.size(), 1u);
    EXPECT_EQ(leak.lights[0].type, LightType::Area);
    SceneDesc pt = d;
    s.run("brilliant_pt")->overrides.apply(pt, 7);
    EXPECT_EQ(pt.render.integrator, IntegratorKind::Pt);
    EXPECT_EQ(pt.render.spp, 7u);
    SceneDesc small = d;
    s.run("brilliant_gpm_small")->overrides.apply(small, 64);
    EXPECT_EQ(small.render.photons.caustic, 50000u);
    EXPECT_FLOAT_EQ(small.lights[1].size.x, 0.02f);
    EXPECT_EQ(small.render.aovs, std::vector<Aov>{Aov::Caustic});
    EXPECT_EQ(
        s.run("sphere_gpm_15")->overrides.describe(64),
        (std::vector<std::string>{"render.integrator=gpm", "render.grouping.valid_fraction=0.2",
                                  "render.aovs+=caustic"}));
}

// The leak experiment (figs. 5.7-5.8) at a tenth of its size: PM leaks, GPM's right room is
// exactly black, and the page says so in Markdown and JSON.
TEST(DissertationSuite, LeakExperimentRunsInProcess) {
    test::TempDir d("experiments_leak");
    ReproduceOptions o;
    o.outDir = (d.path / "out").string();
    o.scenes = std::string(GPM_SOURCE_DIR) + "/scenes/dissertation";
    o.scale = 0.1;
    o.ptSpp = 4;
    o.threads = 2;
    o.only = {"rooms_pm", "rooms_gpm", "rooms_pm_leak", "rooms_gpm_leak", "rooms_pt_leak"};
    ReproduceResult r = runExperiments(dissertationSuite(), o);
    ASSERT_EQ(r.status, 0) << r.error;
    EXPECT_EQ(r.failures, 0u);
    auto gpmLeak = r.measurements.find("leak.rooms_gpm_leak");
    auto pmLeak = r.measurements.find("leak.rooms_pm_leak");
    ASSERT_TRUE(gpmLeak && pmLeak);
    EXPECT_EQ(gpmLeak->value, 0.0);
    EXPECT_GT(pmLeak->value, 0.0);

    const ReportSection* leak = section(r.report, "Figs. 5.7-5.8: light leakage through a "
                                                  "zero-thickness wall");
    ASSERT_NE(leak, nullptr);
    auto findings = blocks<ReportFinding>(*leak);
    ASSERT_EQ(findings.size(), 1u);
    EXPECT_EQ(findings[0]->verdict, Verdict::Holds);
    EXPECT_NE(findings[0]->evidence.find("GPM's 0,"), std::string::npos) << findings[0]->evidence;
    auto tables = blocks<ResultTable>(*leak);
    ASSERT_EQ(tables.size(), 1u);
    ASSERT_EQ(tables[0]->rows.size(), 3u);
    EXPECT_EQ(tables[0]->rows[0], (std::vector<std::string>{"rooms_gpm_leak", "0"}));
    // Sections whose runs did not render are left out; table 5.1 and the summary are there.
    EXPECT_EQ(section(r.report, "Figs. 5.1-5.4: the glass sphere (32,512 faces)"), nullptr);
    const ReportSection* t51 = section(r.report, "Table 5.1: times (seconds)");
    ASSERT_NE(t51, nullptr);
    ASSERT_EQ(blocks<ResultTable>(*t51).size(), 1u);
    EXPECT_EQ(blocks<ResultTable>(*t51)[0]->rows[2][8], "272.1") << "the dissertation's time";
    EXPECT_NE(blocks<ResultTable>(*t51)[0]->rows[2][7], "-") << "our photon pass, measured";
    ASSERT_NE(section(r.report, "Findings"), nullptr);

    std::string md = gpm::test::readAll(r.markdownPath);
    EXPECT_NE(md.find("- **Finding (PM leaks, GPM does not): holds.**"), std::string::npos) << md;
    EXPECT_NE(md.find("| rooms_gpm_leak | 0 |"), std::string::npos);
    EXPECT_TRUE(fs::exists(fs::path(r.imageDir) / "rooms_pm_leak.png"));
    nlohmann::json j = nlohmann::json::parse(gpm::test::readAll(r.jsonPath));
    ASSERT_EQ(j["findings"].size(), 1u);
    EXPECT_EQ(j["findings"][0]["verdict"], "holds");
    EXPECT_EQ(j["values"]["leak.rooms_gpm_leak"]["value"], 0.0);
    ASSERT_EQ(j["runs"].size(), 24u);
    EXPECT_EQ(j["runs"][9]["id"], "rooms_gpm_leak");
    EXPECT_EQ(j["runs"][9]["overrides"][1], "lights.point=none");
    EXPECT_EQ(j["runs"][9]["rendered"], true);
    EXPECT_EQ(j["runs"][0]["rendered"], false);
    EXPECT_EQ(gpm::test::readAll(fs::path(o.outDir) / "runs.csv").substr(0, 9), "run,fig.,");
}

// A suite of our own on a tiny scene: PM against itself and GPM, with findings that must hold
// (PM's caustic energy relative to its own region is 1) and must not (GPM's energy above twice
// PM's), and a resumed second run that reads the stored renders back.
TEST(ExperimentSuiteRun, FindingsTablesAndResume) {
    test::TempDir d("experiments_suite");
    fs::create_directories(d.path / "scenes");
    d.write("scenes/tiny.yaml", kTinyScene);
    ExperimentSuite s;
    s.title = "Tiny";
    SceneOverrides pm, gpm;
    pm.integrator = IntegratorKind::Pm, gpm.integrator = IntegratorKind::Gpm;
    pm.causticAov = gpm.causticAov = true;
    s.runs = {{"pm", "tiny.yaml", "1", "PM", pm}, {"gpm", "tiny.yaml", "2", "GPM", gpm}};
    Experiment e{"caustic", "Caustic", {"pm", "gpm"}, {}, {}};
    e.measures = {measure("caustic_region", {}, "pm", "all"),
                  measure("caustic_energy", {"pm", "gpm"}, "pm", "all"),
                  measure("edge_width_normal", {"pm", "gpm"}, "pm", "all"),
                  measure("stat", {"pm", "gpm"}, "", "phases.total_s")};
    e.page = {
        FigureSpec{{"PM", "GPM"}, {{"pm", "gpm"}}},
        TableSpec{{"run", "energy", "seconds"},
                  {"{caption.$run}", "{caustic_energy.$run}", "$1"},
                  {{"pm", {"a"}}, {"gpm", {"b"}}},
                  true},
        expect("PM is its own reference", "", "region {region_px.all.pm} px",
               {between("PM's energy 1", "caustic_energy.pm", 0.999999, 1.000001)}),
        expect("GPM doubles the caustic", "", "",
               {greater("GPM's energy above twice PM's", "caustic_energy.gpm", "caustic_energy.pm",
                        2)},
               "as expected"),
    };
    s.experiments = {e};
    ReproduceOptions o;
    o.outDir = (d.path / "out").string();
    o.scenes = (d.path / "scenes").string();
    std::vector<std::string> log;
    o.log = [&log](const std::string& l) { log.push_back(l); };
    ReproduceResult r = runExperiments(s, o);
    ASSERT_EQ(r.status, 0) << r.error;
    ASSERT_TRUE(r.measurements.find("region_px.all.pm"));
    EXPECT_GT(r.measurements.find("region_px.all.pm")->value, 0);
    const ReportSection* sec = section(r.report, "Caustic");
    ASSERT_NE(sec, nullptr);
    auto findings = blocks<ReportFinding>(*sec);
    ASSERT_EQ(findings.size(), 2u);
    EXPECT_EQ(findings[0]->verdict, Verdict::Holds) << findings[0]->checks[0].text;
    EXPECT_EQ(findings[1]->verdict, Verdict::DoesNotHold) << findings[1]->checks[0].text;
    EXPECT_EQ(findings[1]->note, "as expected");
    auto table = blocks<ResultTable>(*sec);
    ASSERT_EQ(table.size(), 1u);
    ASSERT_EQ(table[0]->rows.size(), 2u);
    EXPECT_EQ(table[0]->rows[0], (std::vector<std::string>{"PM", "1", "a"}));
    EXPECT_NE(table[0]->rows[1][1], "-");
    auto figures = blocks<ReportFigureGrid>(*sec);
    ASSERT_EQ(figures.size(), 1u);
    EXPECT_EQ(figures[0]->rows[0][1].path, "results/gpm.png");
    EXPECT_TRUE(fs::exists(d.path / "out" / "results" / "gpm.png"));
    nlohmann::json j = nlohmann::json::parse(gpm::test::readAll(r.jsonPath));
    EXPECT_EQ(j["title"], "Tiny");
    EXPECT_EQ(j["findings"][1]["verdict"], "does not hold");
    EXPECT_NE(gpm::test::readAll(r.markdownPath)
                  .find("- **Finding (GPM doubles the caustic): does not hold.**"),
              std::string::npos);

    // Again: both renders are read back, the values are the same.
    ReproduceResult again = runExperiments(s, o);
    ASSERT_EQ(again.status, 0);
    EXPECT_TRUE(again.runs.at("pm").result.skipped && again.runs.at("gpm").result.skipped);
    EXPECT_EQ(again.measurements.find("caustic_energy.gpm")->value,
              r.measurements.find("caustic_energy.gpm")->value);
    EXPECT_EQ(again.measurements.texts.at("edge_normal.all.gpm"),
              r.measurements.texts.at("edge_normal.all.gpm"));
}

TEST(ExperimentSuiteRun, MissingSceneIsBadInput) {
    test::TempDir d("experiments_missing");
    ExperimentSuite s;
    s.runs = {{"a", "none.yaml", "", "", {}}};
    ReproduceOptions o;
    o.outDir = (d.path / "out").string();
    o.scenes = d.path.string();
    ReproduceResult r = runExperiments(s, o);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.error.find("none.yaml"), std::string::npos) << r.error;
}

// A study in-process: a row per method and budget, pt's error falls with its budget, the report
// has a time-to-reach section per metric, and study.{md,csv,json} are written.
TEST(StudyRun, RowsTablesAndReport) {
    test::TempDir d("experiments_study");
    StudyOptions o;
    o.scene = d.write("tiny.yaml", kTinyScene).string();
    o.methods = {"pt", "pm"};
    o.budgets = {1, 16};
    o.photons = 2000;
    o.referenceSpp = 256;
    o.outDir = (d.path / "out").string();
    StudyResult r = runStudy(o);
    ASSERT_EQ(r.status, 0) << r.error;
    ASSERT_EQ(r.rows.size(), 4u);
    EXPECT_EQ(r.rows[0].method, "pt");
    EXPECT_EQ(r.rows[1].spp, 16u);
    EXPECT_EQ(r.rows[3].photons, 32000u);
    // pt's RMSE against the 256-spp reference: 1 spp vs 16 spp, error must drop (∝ 1/sqrt(spp)).
    EXPECT_LT(r.rows[1].rmse, 0.6 * r.rows[0].rmse);
    ASSERT_EQ(r.table.rows.size(), 4u);
    EXPECT_EQ(r.table.headers[5], "RMSE");
    ASSERT_TRUE(r.causticRegionPixels);
    EXPECT_GT(*r.causticRegionPixels, 0u);
    EXPECT_FALSE(std::isnan(r.rows[2].causticRmse));
    ASSERT_EQ(r.report.sections.size(), 3u);
    EXPECT_EQ(r.report.sections[0].title, "Time to reach a RMSE");
    auto quantiles = blocks<ResultTable>(r.report.sections[0]);
    ASSERT_EQ(quantiles.size(), 1u);
    EXPECT_EQ(quantiles[0]->rows.size(), 3u);
    EXPECT_EQ(quantiles[0]->headers, (std::vector<std::string>{"RMSE", "pt s", "pm s", "first"}));
    fs::path out(o.outDir);
    EXPECT_EQ(gpm::test::readAll(out / "study.md"), r.report.toMarkdown());
    EXPECT_EQ(gpm::test::readAll(out / "study.csv"), r.table.toCsv());
    nlohmann::json j = nlohmann::json::parse(gpm::test::readAll(out / "study.json"));
    EXPECT_EQ(j["title"], "Study: tiny");
    EXPECT_TRUE(fs::exists(out / "study_rmse.png"));
    EXPECT_TRUE(fs::exists(out / "study_caustic_rmse.svg"));

    // The same budgets as separate renders (--budget-mode scaled) and as seconds of passes.
    o.mode = StudyOptions::Mode::Scaled;
    o.outDir = (d.path / "scaled").string();
    StudyResult scaled = runStudy(o);
    ASSERT_EQ(scaled.status, 0) << scaled.error;
    ASSERT_EQ(scaled.rows.size(), 4u);
    EXPECT_EQ(scaled.rows[1].spp, 16u);
    EXPECT_LT(scaled.rows[1].rmse, 0.6 * scaled.rows[0].rmse);
    EXPECT_TRUE(fs::exists(fs::path(o.outDir) / "pt_b16.exr"));
    o.mode = StudyOptions::Mode::Seconds;
    o.methods = {"pt"};
    o.budgets = {1, 2};
    o.outDir = (d.path / "seconds").string();
    StudyResult timed = runStudy(o);
    ASSERT_EQ(timed.status, 0) << timed.error;
    ASSERT_EQ(timed.rows.size(), 2u);
    EXPECT_GE(timed.rows[1].spp, timed.rows[0].spp); // more passes within 2 s than within 1 s
    EXPECT_TRUE(fs::exists(fs::path(o.outDir) / "pt.exr"));

    o.methods = {"pt", "bdpt"};
    StudyResult bad = runStudy(o);
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.error.find("bdpt"), std::string::npos);
}
