// The experiment report model: templates over measured values, comparisons and finding verdicts,
// and the Markdown and JSON a Report writes.
#include "experiments/finding.h"
#include "experiments/report.h"

#include <gtest/gtest.h>

using namespace gpm;

namespace {
Measurements sample() {
    Measurements m;
    m.set("leak.pm", 0.00114);
    m.set("leak.gpm", 0);
    m.set("width.a", 1.5, 0.03);
    m.set("width.b", 3.37, 0.15);
    m.set("share.a", 0.745);
    m.set("count.a", 40986);
    m.texts["pick"] = "a";
    m.texts["caption.a"] = "round brilliant, GPM";
    return m;
}
} // namespace

TEST(ExperimentTemplate, ExpandsValuesTextsPicksAndRowArguments) {
    Measurements m = sample();
    EXPECT_EQ(expandTemplate("{leak.pm} vs {leak.gpm}", m), "0.00114 vs 0");
    EXPECT_EQ(expandTemplate("{share.a%}%", m), "74.5%");
    EXPECT_EQ(expandTemplate("{width.a±}", m), "1.5 ± 0.03");
    EXPECT_EQ(expandTemplate("{width.b:2}", m), "3.4");
    EXPECT_EQ(expandTemplate("{count.a} px", m), "40986 px") << "whole numbers as integers";
    EXPECT_EQ(expandTemplate("{width.@pick}", m), "1.5");
    EXPECT_EQ(expandTemplate("{caption.$run} ($1)", m, "a", {"x"}), "round brilliant, GPM (x)");
    EXPECT_EQ(expandTemplate("{nothing.here}", m), "-");
    EXPECT_EQ(expandTemplate("no braces", m), "no braces");
}

TEST(ExperimentFinding, ComparisonsHoldFailOrAreNotMeasured) {
    Measurements m = sample();
    ReportCheck leak = evaluate(less("GPM below half PM", "leak.gpm", "leak.pm", 0.5), m);
    ASSERT_TRUE(leak.holds);
    EXPECT_TRUE(*leak.holds);
    EXPECT_EQ(leak.text, "GPM below half PM: 0 < 0.5 × 0.00114");
    // a narrower than b by 1.87 px, two combined standard errors are 0.31 px.
    ReportCheck narrow = evaluate(narrower("a narrower", "width.a", "width.b"), m);
    EXPECT_TRUE(narrow.holds && *narrow.holds);
    EXPECT_EQ(narrow.text,
              "a narrower: 1.5 ± 0.03 < 3.37 ± 0.15 beyond two combined standard errors");
    ReportCheck wider = evaluate(narrower("b narrower", "width.b", "width.a"), m);
    EXPECT_TRUE(wider.holds && !*wider.holds);
    // Within the margin: not narrower.
    m.set("width.c", 1.7, 0.1);
    ReportCheck close = evaluate(narrower("a narrower than c", "width.a", "width.c"), m);
    EXPECT_TRUE(close.holds && !*close.holds);
    EXPECT_TRUE(*evaluate(less("plainly", "width.a", "width.c"), m).holds);
    ReportCheck in = evaluate(between("share", "share.a", 0.8, 1.2), m);
    EXPECT_TRUE(in.holds && !*in.holds);
    EXPECT_EQ(in.text, "share: 0.745 in [0.8, 1.2]");
    ReportCheck greaterThan = evaluate(above("share", "share.a", 0.25), m);
    EXPECT_TRUE(greaterThan.holds && *greaterThan.holds);
    EXPECT_TRUE(*evaluate(greater("pm above gpm", "leak.pm", "leak.gpm"), m).holds);
    ReportCheck missing = evaluate(less("x", "leak.pt", "leak.pm"), m);
    EXPECT_FALSE(missing.holds);
    EXPECT_NE(missing.text.find("- < "), std::string::npos) << missing.text;
}

TEST(ExperimentFinding, VerdictCountsChecksNotContextAndHonoursPreconditions) {
    Measurements m = sample();
    Comparison yes = less("yes", "leak.gpm", "leak.pm");
    Comparison no = less("no", "leak.pm", "leak.gpm");
    Comparison unmeasured = less("?", "leak.pt", "leak.pm");
    ExpectedFinding f = expect("t {caption.a}", "", "PM {leak.pm}", {yes});
    ReportFinding r = evaluate(f, m);
    EXPECT_EQ(r.verdict, Verdict::Holds);
    EXPECT_EQ(r.title, "t round brilliant, GPM");
    EXPECT_EQ(r.evidence, "PM 0.00114");
    f.checks = {yes, no};
    f.whenNot = "because {leak.pm}";
    r = evaluate(f, m);
    EXPECT_EQ(r.verdict, Verdict::Partly);
    EXPECT_EQ(r.note, "because 0.00114");
    f.checks = {no};
    f.context = {yes};
    r = evaluate(f, m);
    EXPECT_EQ(r.verdict, Verdict::DoesNotHold);
    ASSERT_EQ(r.checks.size(), 2u);
    EXPECT_FALSE(r.checks[1].counts);
    f.checks = {yes, unmeasured};
    EXPECT_EQ(evaluate(f, m).verdict, Verdict::NotMeasured);
    f.checks = {yes};
    f.preconditions = {no};
    r = evaluate(f, m);
    EXPECT_EQ(r.verdict, Verdict::NotMeasured);
    EXPECT_NE(r.note.find("precondition no"), std::string::npos) << r.note;
}

TEST(ExperimentReport, MarkdownAndJsonCarryEveryBlock) {
    Report rep;
    rep.title = "Title";
    rep.preamble = {ReportParagraph{"Intro."}};
    ResultTable t;
    t.headers = {"run", "leak"};
    t.rows = {{"pm", "0.1"}};
    ReportFinding f;
    f.title = "PM leaks";
    f.verdict = Verdict::Holds;
    f.checks = {{"GPM below PM: 0 < 0.1", true, true}};
    ReportFigureGrid g{
        {"PM", "GPM"},
        {{ReportFigure{"pm", "results/pm.png", "", ""}, ReportFigure{"gpm", "", "", ""}}}};
    rep.sections = {{"Leak", {g, t, ReportList{{"one", "two"}}, f, f}}};
    std::string md = rep.toMarkdown();
    EXPECT_EQ(md.rfind("# Title\n\nIntro.\n\n## Leak\n\n", 0), 0u) << md;
    EXPECT_NE(md.find("| ![pm](results/pm.png) | (not rendered) |"), std::string::npos) << md;
    EXPECT_NE(md.find("| pm | 0.1 |"), std::string::npos);
    EXPECT_NE(md.find("- one\n- two\n"), std::string::npos);
    EXPECT_NE(md.find("- **Finding (PM leaks): holds.** Checks: GPM below PM: 0 < 0.1 (holds).\n- "
                      "**Finding"),
              std::string::npos)
        << "consecutive findings form one list\n"
        << md;
    EXPECT_EQ(md.substr(md.size() - 2), ".\n") << "one newline at the end";
    nlohmann::json j = nlohmann::json::parse(rep.toJson().dump());
    EXPECT_EQ(j["title"], "Title");
    ASSERT_EQ(j["sections"][0]["blocks"].size(), 5u);
    EXPECT_EQ(j["sections"][0]["blocks"][0]["type"], "figures");
    EXPECT_EQ(j["sections"][0]["blocks"][0]["rows"][0][1]["problem"], "not rendered");
    EXPECT_EQ(j["sections"][0]["blocks"][1]["rows"][0][1], "0.1");
    EXPECT_EQ(j["sections"][0]["blocks"][3]["checks"][0]["holds"], true);
    ASSERT_EQ(j["findings"].size(), 2u);
    EXPECT_EQ(j["findings"][0]["verdict"], "holds");
    EXPECT_EQ(rep.findings().size(), 2u);
}
