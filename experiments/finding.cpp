// Templates and finding evaluation over an experiment's measured values.
#include "experiments/finding.h"

#include "experiments/table.h"

#include <cctype>

namespace gpm {

void Measurements::set(const std::string& key, double value, double stdError) {
    values[key] = {value, stdError};
}

std::string Measurements::resolve(const std::string& key) const {
    std::string out;
    for (size_t i = 0; i < key.size();) {
        if (key[i] != '@') {
            out += key[i++];
            continue;
        }
        size_t j = i + 1;
        while (j < key.size() && key[j] != '.') ++j;
        auto it = texts.find(key.substr(i + 1, j - i - 1));
        out += it == texts.end() ? "?" : it->second;
        i = j;
    }
    return out;
}

std::optional<Measured> Measurements::find(const std::string& key) const {
    auto it = values.find(resolve(key));
    if (it == values.end() || !std::isfinite(it->second.value)) return std::nullopt;
    return it->second;
}

std::string valueText(double v, int digits) {
    if (std::isfinite(v) && v == std::round(v) && std::abs(v) < 1e15)
        return std::to_string(static_cast<long long>(v));
    return fmtNumber(v, digits);
}

namespace {

std::string substitute(const std::string& text, const std::string& run,
                       const std::vector<std::string>& args) {
    std::string out;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '$' && text.compare(i, 4, "$run") == 0) {
            out += run, i += 3;
        } else if (text[i] == '$' && i + 1 < text.size() &&
                   std::isdigit(static_cast<unsigned char>(text[i + 1]))) {
            size_t n = size_t(text[i + 1] - '0');
            out += n >= 1 && n <= args.size() ? args[n - 1] : std::string();
            ++i;
        } else {
            out += text[i];
        }
    }
    return out;
}

std::string field(const std::string& spec, const Measurements& m) {
    std::string key = spec, format;
    size_t cut = spec.find_first_of(":%");
    if (cut == std::string::npos && spec.size() >= 2 && spec.compare(spec.size() - 2, 2, "±") == 0)
        cut = spec.size() - 2;
    if (cut != std::string::npos) key = spec.substr(0, cut), format = spec.substr(cut);
    std::string resolved = m.resolve(key);
    if (auto t = m.texts.find(resolved); t != m.texts.end()) return t->second;
    auto v = m.values.find(resolved);
    if (v == m.values.end()) return "-";
    if (format == "%") return valueText(100 * v->second.value);
    if (format == "±") return valueText(v->second.value) + " ± " + valueText(v->second.stdError, 2);
    if (!format.empty() && format[0] == ':')
        return valueText(v->second.value, std::stoi(format.substr(1)));
    return valueText(v->second.value);
}

std::string withError(const Measured& v, bool error) {
    return valueText(v.value) + (error ? " ± " + valueText(v.stdError, 2) : "");
}

} // namespace

std::string expandTemplate(const std::string& text, const Measurements& m, const std::string& run,
                           const std::vector<std::string>& args) {
    std::string s = substitute(text, run, args), out;
    for (size_t i = 0; i < s.size(); ++i) {
        size_t close = s[i] == '{' ? s.find('}', i) : std::string::npos;
        if (close == std::string::npos) {
            out += s[i];
            continue;
        }
        out += field(s.substr(i + 1, close - i - 1), m);
        i = close;
    }
    return out;
}

ReportCheck evaluate(const Comparison& c, const Measurements& m) {
    ReportCheck out;
    std::optional<Measured> l = m.find(c.lhs);
    std::optional<Measured> r =
        c.rhs.empty() ? std::optional<Measured>(Measured{1, 0}) : m.find(c.rhs);
    std::string lhsText = l ? withError(*l, c.beyondErrors) : "-";
    std::string rhsText = c.rhs.empty() ? "" : r ? withError(*r, c.beyondErrors) : "-";
    std::string numbers;
    if (c.relation == Relation::Between) {
        numbers = lhsText + " in [" + valueText(c.low) + ", " + valueText(c.high) + "]" +
                  (c.rhs.empty() ? "" : " × " + rhsText);
    } else {
        std::string scaled = c.rhs.empty()   ? valueText(c.factor)
                             : c.factor == 1 ? rhsText
                                             : valueText(c.factor) + " × " + rhsText;
        numbers = lhsText + (c.relation == Relation::Less ? " < " : " > ") + scaled +
                  (c.beyondErrors ? " beyond two combined standard errors" : "");
    }
    out.text = expandTemplate(c.label, m) + ": " + numbers;
    if (!l || !r) return out;
    double base = r->value,
           margin = c.beyondErrors ? 2 * std::hypot(l->stdError, c.factor * r->stdError) : 0;
    switch (c.relation) {
    case Relation::Less:
        out.holds = l->value + margin < c.factor * base;
        break;
    case Relation::Greater:
        out.holds = l->value > c.factor * base + margin;
        break;
    case Relation::Between:
        out.holds = l->value >= c.low * base && l->value <= c.high * base;
        break;
    }
    return out;
}

ReportFinding evaluate(const ExpectedFinding& f, const Measurements& m) {
    ReportFinding out;
    out.title = expandTemplate(f.title, m);
    out.claim = expandTemplate(f.claim, m);
    out.evidence = expandTemplate(f.evidence, m);
    size_t holding = 0, unmeasured = 0;
    for (const Comparison& c : f.checks) {
        out.checks.push_back(evaluate(c, m));
        if (!out.checks.back().holds)
            ++unmeasured;
        else if (*out.checks.back().holds)
            ++holding;
    }
    for (const Comparison& c : f.context) {
        out.checks.push_back(evaluate(c, m));
        out.checks.back().counts = false;
    }
    out.verdict = unmeasured || f.checks.empty() ? Verdict::NotMeasured
                  : holding == f.checks.size()   ? Verdict::Holds
                  : holding == 0                 ? Verdict::DoesNotHold
                                                 : Verdict::Partly;
    for (const Comparison& c : f.preconditions) {
        ReportCheck p = evaluate(c, m);
        if (p.holds && *p.holds) continue;
        out.verdict = Verdict::NotMeasured;
        out.note = "Not measured here: the precondition " + p.text +
                   (p.holds ? " does not hold." : " was not measured.");
        return out;
    }
    if (out.verdict == Verdict::Partly || out.verdict == Verdict::DoesNotHold)
        out.note = expandTemplate(f.whenNot, m);
    return out;
}

} // namespace gpm
