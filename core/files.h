// Whole-file reads and file-safe names, shared by the parser, the job store and the commands.
#pragma once

#include <string>

namespace gpm {

// The whole file into `out` (bytes as stored); false when `path` is not a readable regular file.
bool readFile(const std::string& path, std::string& out);

// `name` as a file name inside a folder: letters, digits and - _ . = kept, anything else '_', no
// leading dot (so never hidden, never ".."); `fallback` when nothing is left.
std::string safeFileName(const std::string& name, const std::string& fallback);

} // namespace gpm
