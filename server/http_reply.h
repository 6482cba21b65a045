// Internal to server/: how handlers answer. Every error is JSON, {"errors": [{file, line,
// column, path, message}]}; the representation follows ?format= or Accept.
#pragma once

#include "experiments/stats_table.h"
#include "sceneformat/parser.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gpm::server {

nlohmann::json errorItem(const std::string& message, const std::string& path = "",
                         const std::string& file = "", int line = 0, int column = 0);
void sendJson(httplib::Response& res, int status, const nlohmann::json& body);
void sendError(httplib::Response& res, int status, const std::string& message,
               const std::string& path = "");
// The errors (or the warnings) of a parse, located.
nlohmann::json sceneErrorsJson(const std::vector<SceneError>& errors, bool warnings);
// 400 with every error and warning of a parse that failed; `fallback` when none is an error.
void sendInvalid(httplib::Response& res, const std::vector<SceneError>& errors,
                 const std::string& fallback);

// Which representation the client asked for: ?format= wins over Accept ("json", "md", "csv").
std::string wantedFormat(const httplib::Request& req);
// ?form= of a stats table (summary when absent); answers 400 and returns nothing when unknown.
std::optional<StatsForm> wantedForm(const httplib::Request& req, httplib::Response& res);

// Streams a file in 64 KiB pieces (images can be large); false when it cannot be opened.
bool sendFile(httplib::Response& res, const std::string& path, const char* type);

} // namespace gpm::server
