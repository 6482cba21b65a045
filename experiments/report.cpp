// Markdown and JSON of a Report.
#include "experiments/report.h"

namespace gpm {
namespace {

template <class... F> struct Overloaded : F... { using F::operator()...; };
template <class... F> Overloaded(F...) -> Overloaded<F...>;

std::string figureMarkdown(const ReportFigure& f) {
    if (f.path.empty())
        return "(" + (f.problem.empty() ? std::string("not rendered") : f.problem) + ")";
    std::string s = "![" + f.id + "](" + f.path + ")";
    if (!f.link.empty()) {
        size_t dot = f.link.rfind('.');
        std::string kind = dot == std::string::npos ? "other" : f.link.substr(dot + 1);
        for (char& c : kind) c = char(std::toupper(static_cast<unsigned char>(c)));
        s += " ([" + kind + "](" + f.link + "))";
    }
    return s;
}

std::string checkText(const ReportCheck& c) {
    return c.text + " (" + (c.holds ? (*c.holds ? "holds" : "does not hold") : "not measured") +
           (c.counts ? "" : ", context") + ")";
}

std::string findingMarkdown(const ReportFinding& f) {
    std::string s = "- **Finding (" + f.title + "): " + toString(f.verdict) + ".**";
    if (!f.claim.empty()) s += " Claim: " + f.claim;
    if (!f.evidence.empty()) s += " Measured: " + f.evidence;
    if (!f.checks.empty()) {
        s += " Checks: ";
        for (size_t i = 0; i < f.checks.size(); ++i) s += (i ? "; " : "") + checkText(f.checks[i]);
        s += ".";
    }
    if (!f.note.empty()) s += " " + f.note;
    return s + "\n";
}

std::string blockMarkdown(const ReportBlock& b) {
    return std::visit(Overloaded{
                          [](const ReportParagraph& p) { return p.text + "\n"; },
                          [](const ReportList& l) {
                              std::string s;
                              for (auto& i : l.items) s += "- " + i + "\n";
                              return s;
                          },
                          [](const ResultTable& t) { return t.toMarkdown(); },
                          [](const ReportFigureGrid& g) {
                              ResultTable t;
                              t.headers = g.headers;
                              for (auto& row : g.rows) {
                                  std::vector<std::string> cells;
                                  for (auto& f : row) cells.push_back(figureMarkdown(f));
                                  t.rows.push_back(cells);
                              }
                              return t.toMarkdown();
                          },
                          [](const ReportFinding& f) { return findingMarkdown(f); },
                      },
                      b);
}

nlohmann::json figureJson(const ReportFigure& f) {
    nlohmann::json j = {{"id", f.id}};
    if (!f.path.empty()) j["path"] = f.path;
    if (!f.link.empty()) j["link"] = f.link;
    if (f.path.empty()) j["problem"] = f.problem.empty() ? "not rendered" : f.problem;
    return j;
}

nlohmann::json findingJson(const ReportFinding& f) {
    nlohmann::json checks = nlohmann::json::array();
    for (auto& c : f.checks)
        checks.push_back({{"text", c.text},
                          {"holds", c.holds ? nlohmann::json(*c.holds) : nlohmann::json()},
                          {"counts", c.counts}});
    return {{"type", "finding"},
            {"title", f.title},
            {"claim", f.claim},
            {"evidence", f.evidence},
            {"verdict", toString(f.verdict)},
            {"checks", checks},
            {"note", f.note}};
}

nlohmann::json blockJson(const ReportBlock& b) {
    return std::visit(Overloaded{
                          [](const ReportParagraph& p) -> nlohmann::json {
                              return {{"type", "paragraph"}, {"text", p.text}};
                          },
                          [](const ReportList& l) -> nlohmann::json {
                              return {{"type", "list"}, {"items", l.items}};
                          },
                          [](const ResultTable& t) -> nlohmann::json {
                              return {{"type", "table"}, {"headers", t.headers}, {"rows", t.rows}};
                          },
                          [](const ReportFigureGrid& g) -> nlohmann::json {
                              nlohmann::json rows = nlohmann::json::array();
                              for (auto& row : g.rows) {
                                  nlohmann::json r = nlohmann::json::array();
                                  for (auto& f : row) r.push_back(figureJson(f));
                                  rows.push_back(r);
                              }
                              return {{"type", "figures"}, {"headers", g.headers}, {"rows", rows}};
                          },
                          [](const ReportFinding& f) { return findingJson(f); },
                      },
                      b);
}

} // namespace

const char* toString(Verdict v) {
    switch (v) {
    case Verdict::Holds:
        return "holds";
    case Verdict::Partly:
        return "partly holds";
    case Verdict::DoesNotHold:
        return "does not hold";
    case Verdict::NotMeasured:
        break;
    }
    return "not measured";
}

std::vector<const ReportFinding*> Report::findings() const {
    std::vector<const ReportFinding*> out;
    for (auto& s : sections)
        for (auto& b : s.blocks)
            if (auto* f = std::get_if<ReportFinding>(&b)) out.push_back(f);
    return out;
}

std::string Report::toMarkdown() const {
    std::string s = "# " + title + "\n\n";
    auto blocks = [&s](const std::vector<ReportBlock>& bs) {
        for (size_t i = 0; i < bs.size(); ++i) {
            // Consecutive findings form one list.
            bool joined = i + 1 < bs.size() && std::holds_alternative<ReportFinding>(bs[i]) &&
                          std::holds_alternative<ReportFinding>(bs[i + 1]);
            s += blockMarkdown(bs[i]) + (joined ? "" : "\n");
        }
    };
    blocks(preamble);
    for (auto& sec : sections) {
        s += "## " + sec.title + "\n\n";
        blocks(sec.blocks);
    }
    while (s.size() > 1 && s[s.size() - 1] == '\n' && s[s.size() - 2] == '\n') s.pop_back();
    return s;
}

nlohmann::json Report::toJson() const {
    auto blocks = [](const std::vector<ReportBlock>& bs) {
        nlohmann::json a = nlohmann::json::array();
        for (auto& b : bs) a.push_back(blockJson(b));
        return a;
    };
    nlohmann::json secs = nlohmann::json::array();
    for (auto& sec : sections)
        secs.push_back({{"title", sec.title}, {"blocks", blocks(sec.blocks)}});
    nlohmann::json summary = nlohmann::json::array();
    for (const ReportFinding* f : findings())
        summary.push_back({{"title", f->title}, {"verdict", toString(f->verdict)}});
    return {{"title", title},
            {"preamble", blocks(preamble)},
            {"sections", secs},
            {"findings", summary}};
}

} // namespace gpm
