// JSON answers, located errors, representation choice and file streaming for the handlers.
#include "server/http_reply.h"

#include <filesystem>
#include <fstream>
#include <memory>

using nlohmann::json;

namespace gpm::server {

json errorItem(const std::string& message, const std::string& path, const std::string& file,
               int line, int column) {
    return {
        {"file", file}, {"line", line}, {"column", column}, {"path", path}, {"message", message}};
}

void sendJson(httplib::Response& res, int status, const json& body) {
    res.status = status;
    // Request paths, names and scene keys echoed back may hold invalid UTF-8: replace it (U+FFFD)
    // rather than let dump() throw, which in the error handler would terminate the server.
    res.set_content(body.dump(2, ' ', false, json::error_handler_t::replace) + "\n",
                    "application/json");
}

void sendError(httplib::Response& res, int status, const std::string& message,
               const std::string& path) {
    sendJson(res, status, {{"errors", json::array({errorItem(message, path)})}});
}

json sceneErrorsJson(const std::vector<SceneError>& errors, bool warnings) {
    json arr = json::array();
    for (auto& e : errors)
        if (e.warning == warnings)
            arr.push_back(errorItem(e.message, e.path, e.file, e.line, e.column));
    return arr;
}

void sendInvalid(httplib::Response& res, const std::vector<SceneError>& errors,
                 const std::string& fallback) {
    json body = {{"errors", sceneErrorsJson(errors, false)},
                 {"warnings", sceneErrorsJson(errors, true)}};
    if (body["errors"].empty()) body["errors"].push_back(errorItem(fallback));
    sendJson(res, 400, body);
}

std::string wantedFormat(const httplib::Request& req) {
    if (req.has_param("format")) return req.get_param_value("format");
    std::string accept = req.get_header_value("Accept");
    if (accept.find("text/markdown") != std::string::npos) return "md";
    if (accept.find("text/csv") != std::string::npos) return "csv";
    return "json";
}

std::optional<StatsForm> wantedForm(const httplib::Request& req, httplib::Response& res) {
    if (!req.has_param("form")) return StatsForm::Summary;
    std::string text = req.get_param_value("form");
    auto form = parseStatsForm(text);
    if (!form) sendError(res, 400, "unknown form \"" + text + "\" (summary, long)", "form");
    return form;
}

bool sendFile(httplib::Response& res, const std::string& path, const char* type) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    auto in = std::make_shared<std::ifstream>(path, std::ios::binary);
    if (ec || !*in) return false;
    res.set_content_provider(size_t(size), type,
                             [in](size_t offset, size_t length, httplib::DataSink& sink) {
                                 std::vector<char> buf(std::min<size_t>(length, 64 * 1024));
                                 in->seekg(std::streamoff(offset));
                                 in->read(buf.data(), std::streamsize(buf.size()));
                                 if (in->gcount() <= 0) return false;
                                 sink.write(buf.data(), size_t(in->gcount()));
                                 return true;
                             });
    return true;
}

} // namespace gpm::server
