// Captions for the server's contact sheet; the composition is the library's, shared with the CLI.
#include "server/contact_sheet.h"

#include "experiments/contact_sheet.h"

#include <exception>

namespace gpm::server {

std::string catalogItemCaption(const std::string& name,
                               const std::vector<std::pair<std::string, std::string>>& overrides) {
    std::string s = name;
    // Generated names already spell the values ("cat_ball.radius=0.2"): not twice.
    for (auto& [k, v] : overrides)
        if (name.find(k + "=" + v) == std::string::npos) s += "; " + k + "=" + v;
    return s;
}

bool writeCatalogContactSheet(const std::vector<std::string>& previews,
                              const std::vector<std::string>& names, const nlohmann::json& captions,
                              const std::string& outPath, std::string& error) {
    std::vector<std::string> text;
    for (auto& n : names) {
        auto it = captions.is_object() ? captions.find(n) : captions.end();
        text.push_back(it != captions.end() && it->is_string() ? it->get<std::string>() : n);
    }
    try {
        // 256 px tiles as `gpm catalog` writes, so both sheets read the same.
        writeCaptionedContactSheet(previews, text, outPath, 256);
    } catch (const std::exception& e) {
        error = e.what();
        return false;
    }
    return true;
}

} // namespace gpm::server
