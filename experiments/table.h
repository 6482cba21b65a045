// A plain results table (header + rows of text cells) written as Markdown and CSV.
#pragma once

#include <string>
#include <vector>

namespace gpm {

struct ResultTable {
    std::vector<std::string> headers;
    std::vector<std::vector<std::string>> rows; // each padded/cut to headers.size() on output

    std::string toMarkdown() const;
    std::string toCsv() const; // RFC 4180: cells with , " or newlines are quoted
};

// "%.*g"-style number text; "-" for NaN (a value that does not apply).
std::string fmtNumber(double v, int digits = 4);

} // namespace gpm
