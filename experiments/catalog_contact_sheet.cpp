// Captions for a catalog's contact sheet; the composition is experiments/contact_sheet.h's.
#include "experiments/catalog_contact_sheet.h"

#include "experiments/contact_sheet.h"
#include "sceneformat/parser.h"

namespace gpm {

namespace {
// True when `part` stands in `name` between '-' separators (or at either end).
bool spells(const std::string& name, const std::string& part) {
    if (part.empty()) return true;
    for (size_t at = name.find(part); at != std::string::npos; at = name.find(part, at + 1)) {
        const size_t end = at + part.size();
        if ((at == 0 || name[at - 1] == '-') && (end == name.size() || name[end] == '-'))
            return true;
    }
    return false;
}
} // namespace

std::string catalogItemCaption(const std::string& name,
                               const std::vector<std::pair<std::string, std::string>>& matrix) {
    std::string s = name;
    for (auto& [k, v] : matrix)
        if (!spells(name, catalogValueName(k, v))) s += "; " + k + "=" + v;
    return s;
}

void writeCatalogContactSheet(const std::vector<std::string>& previews,
                              const std::vector<std::string>& captions,
                              const std::string& outPath) {
    writeCaptionedContactSheet(previews, captions, outPath, 256);
}

} // namespace gpm
