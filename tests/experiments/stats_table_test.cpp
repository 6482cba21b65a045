// The stats tables (summary and long form, as Markdown, CSV and JSON), catalog captions and how
// contact-sheet captions wrap.
#include "experiments/catalog_contact_sheet.h"
#include "experiments/contact_sheet.h"
#include "experiments/stats_table.h"

#include <gtest/gtest.h>

using namespace gpm;
using nlohmann::json;

namespace {

RenderStats gpmStats() {
    RenderStats s;
    s.set("scene", "integrator", std::string("gpm"));
    s.set("phases", "photon_pass_s", 6.54321, "s");
    s.set("phases", "cluster_s", 0.125, "s");
    s.set("phases", "merge_s", 1.5, "s");
    s.set("phases", "render_s", 12345.678, "s");
    s.set("phases", "total_s", 12353.9, "s");
    s.set("photons", "caustic_stored", int64_t(1000000), "photons");
    s.set("photons", "global_stored", int64_t(20000), "photons");
    s.set("grouping", "caustic_groups", int64_t(4321), "groups");
    s.set("grouping", "caustic_lod_csv", std::string("level,groups\n0,4321\n"));
    s.set("memory", "peak_rss", int64_t(523400000), "B");
    s.set("image", "nan_samples", int64_t(0), "samples");
    s.set("counts", "rays", int64_t(24), "rays");
    return s;
}

RenderStats ptStats() {
    RenderStats s;
    s.set("scene", "integrator", std::string("pt"));
    s.set("phases", "render_s", 2.0, "s");
    s.set("phases", "total_s", 2.25, "s");
    s.set("memory", "peak_rss", int64_t(100000000), "B");
    s.set("image", "nan_samples", int64_t(3), "samples");
    return s;
}

std::vector<StatsItem> items() {
    return {{"brilliant-diamond", "succeeded", {{"stone.cut", "brilliant"}}, gpmStats()},
            {"pear", "failed", {{"stone.cut", "pear"}, {"render.spp", "4"}}, std::nullopt},
            {"plain", "succeeded", {}, ptStats()}};
}

} // namespace

TEST(StatsTable, SummaryHasTheReadersColumnsAndTheMatrixValues) {
    StatsTable t = summaryTable(items());
    std::vector<std::string> names;
    for (auto& c : t.columns) names.push_back(c.name);
    EXPECT_EQ(names,
              (std::vector<std::string>{"item", "stone.cut", "render.spp", "integrator", "photons",
                                        "groups", "cluster", "merge", "photon pass", "render",
                                        "total", "peak memory", "NaN samples", "state"}));
    EXPECT_EQ(t.columns[size_t(t.column("total"))].unit, "s");
    EXPECT_EQ(t.columns[size_t(t.column("peak memory"))].unit, "MB");
    ASSERT_EQ(t.rows.size(), 3u);
    for (auto& r : t.rows) EXPECT_EQ(r.size(), names.size());
    EXPECT_EQ(t.toMarkdown(),
              "| item | stone.cut | render.spp | integrator | photons | groups | cluster (s) | "
              "merge (s) | photon pass (s) | render (s) | total (s) | peak memory (MB) | NaN "
              "samples | state |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
              "| brilliant-diamond | brilliant | - | gpm | 1020000 | 4321 | 0.125 | 1.5 | 6.543 | "
              "12346 | 12354 | 523.4 | 0 | succeeded |\n"
              "| pear | pear | 4 | - | - | - | - | - | - | - | - | - | - | failed |\n"
              "| plain | - | - | pt | - | - | - | - | - | 2 | 2.25 | 100 | 3 | succeeded |\n");
}

TEST(StatsTable, CsvAndJsonKeepNumbersExact) {
    StatsTable t = summaryTable(items());
    std::string csv = t.toCsv();
    EXPECT_EQ(csv.substr(0, csv.find('\n')),
              "item,stone.cut,render.spp,integrator,photons,groups,cluster (s),merge (s),photon "
              "pass (s),render (s),total (s),peak memory (MB),NaN samples,state");
    EXPECT_NE(csv.find("\nbrilliant-diamond,brilliant,,gpm,1020000,4321,0.125,1.5,6.54321,"
                       "12345.678,12353.9,523.4,0,succeeded\n"),
              std::string::npos)
        << csv;
    json j = t.toJson();
    EXPECT_EQ(j["form"], "summary");
    EXPECT_EQ(j["columns"].size(), j["units"].size());
    EXPECT_EQ(j["rows"][0][size_t(t.column("render"))], 12345.678);
    EXPECT_EQ(j["rows"][0][size_t(t.column("photons"))], 1020000);
    EXPECT_TRUE(j["rows"][1][size_t(t.column("render"))].is_null());
    EXPECT_EQ(j["rows"][1][size_t(t.column("state"))], "failed");
}

TEST(StatsTable, LongFormHasEveryStatisticAndTheMatrix) {
    StatsTable t = longTable(items());
    ASSERT_EQ(t.columns.size(), 5u);
    EXPECT_EQ(t.columns[0].name, "item");
    EXPECT_EQ(t.columns[4].name, "unit");
    // 1 matrix value + 13 statistics, 2 matrix values, 5 statistics.
    EXPECT_EQ(t.rows.size(), 1u + 13u + 2u + 5u);
    std::string csv = t.toCsv();
    EXPECT_EQ(csv.rfind("item,section,key,value,unit\n", 0), 0u);
    EXPECT_NE(csv.find("brilliant-diamond,matrix,stone.cut,brilliant,\n"), std::string::npos);
    EXPECT_NE(csv.find("brilliant-diamond,counts,rays,24,rays\n"), std::string::npos);
    // A text cell with a newline and a comma is quoted, not spread over cells.
    EXPECT_NE(csv.find("brilliant-diamond,grouping,caustic_lod_csv,\"level,groups\n0,4321\n\",\n"),
              std::string::npos)
        << csv;
    EXPECT_NE(t.toMarkdown().find("| plain | image | nan_samples | 3 | samples |"),
              std::string::npos);
    // Sorted as the stats JSON is, so a render read back from its file gives the same rows.
    RenderStats back = RenderStats::fromJson(gpmStats().toJson());
    std::vector<StatsItem> fresh = {{"a", "succeeded", {}, gpmStats()}};
    std::vector<StatsItem> reread = {{"a", "succeeded", {}, back}};
    EXPECT_EQ(longTable(fresh).toCsv(), longTable(reread).toCsv());
    EXPECT_EQ(parseStatsForm("long"), StatsForm::Long);
    EXPECT_EQ(parseStatsForm("summary"), StatsForm::Summary);
    EXPECT_FALSE(parseStatsForm("wide"));
}

TEST(CatalogContactSheet, CaptionsNameTheItemAndTheValuesItDoesNotSpell) {
    EXPECT_EQ(catalogItemCaption("brilliant-diamond",
                                 {{"stone.cut", "brilliant"}, {"stone.material", "diamond"}}),
              "brilliant-diamond");
    EXPECT_EQ(catalogItemCaption("a-3", {{"stone.material", "a"}}), "a-3");
    EXPECT_EQ(
        catalogItemCaption("spp=2-cauchy-2.4-0.01",
                           {{"render.spp", "2"}, {"materials.d.ior", "{cauchy: [2.4, 0.01]}"}}),
        "spp=2-cauchy-2.4-0.01");
    EXPECT_EQ(catalogItemCaption("front", {{"render.spp", "2"}, {"ball.radius", "0.3"}}),
              "front; render.spp=2; ball.radius=0.3");
    EXPECT_EQ(catalogItemCaption("plain", {}), "plain");
}

// One unit per character: the lines break between words and after separators, never inside a
// word; only a word longer than a line is shortened, and the last line when lines run out.
TEST(CatalogContactSheet, CaptionsWrapBetweenWords) {
    auto chars = [](const std::string& s) {
        int n = 0;
        for (unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0; // "…" is one character
        return n;
    };
    using Lines = std::vector<std::string>;
    EXPECT_EQ(wrapCaption("brilliant-diamond", 40, 2, chars), Lines{"brilliant-diamond"});
    EXPECT_EQ(wrapCaption("brilliant-cubic_zirconia", 12, 4, chars),
              (Lines{"brilliant-", "cubic_", "zirconia"}));
    EXPECT_EQ(wrapCaption("front; render.spp=2; ball.radius=0.3", 20, 4, chars),
              (Lines{"front; render.spp=2;", "ball.radius=0.3"}));
    EXPECT_EQ(wrapCaption("pavilion_angle=40.75", 12, 4, chars),
              (Lines{"pavilion_", "angle=40.75"}));
    EXPECT_EQ(wrapCaption("stone.proportions.table", 12, 4, chars),
              (Lines{"stone.", "proportions.", "table"}));
    // A number keeps its decimal point; a word too long for any line is shortened.
    EXPECT_EQ(wrapCaption("0.123456789", 6, 2, chars), Lines{"0.123\u2026"});
    EXPECT_EQ(wrapCaption("supercalifragilistic x", 8, 3, chars), (Lines{"superca\u2026", "x"}));
    // Out of lines: the last one ends with the ellipsis.
    EXPECT_EQ(wrapCaption("one two three four", 5, 2, chars), (Lines{"one", "two\u2026"}));
    for (const std::string& line : wrapCaption("a b c d e f g h i j k l", 5, 10, chars))
        EXPECT_LE(chars(line), 5) << line;
}
