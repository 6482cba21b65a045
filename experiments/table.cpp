// Markdown and CSV text of a ResultTable.
#include "experiments/table.h"

#include <cmath>
#include <cstdio>

namespace gpm {
namespace {

std::string cell(const std::vector<std::string>& row, size_t i) {
    return i < row.size() ? row[i] : std::string();
}

std::string markdownCell(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '|')
            out += "\\|";
        else if (c == '\n')
            out += ' ';
        else
            out += c;
    }
    return out;
}

std::string csvCell(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) {
        if (c == '"') out += '"';
        out += c;
    }
    return out + "\"";
}

} // namespace

std::string ResultTable::toMarkdown() const {
    std::string s = "|";
    for (auto& h : headers) s += " " + markdownCell(h) + " |";
    s += "\n|";
    for (size_t i = 0; i < headers.size(); ++i) s += "---|";
    s += "\n";
    for (auto& r : rows) {
        s += "|";
        for (size_t i = 0; i < headers.size(); ++i) s += " " + markdownCell(cell(r, i)) + " |";
        s += "\n";
    }
    return s;
}

std::string ResultTable::toCsv() const {
    std::string s;
    for (size_t i = 0; i < headers.size(); ++i) s += (i ? "," : "") + csvCell(headers[i]);
    s += "\n";
    for (auto& r : rows) {
        for (size_t i = 0; i < headers.size(); ++i) s += (i ? "," : "") + csvCell(cell(r, i));
        s += "\n";
    }
    return s;
}

std::string fmtNumber(double v, int digits) {
    if (std::isnan(v)) return "-";
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

} // namespace gpm
