// Store fixtures shared by the contract tests: a fresh SQLite folder, or a fresh database on the
// PostgreSQL server at GPM_TEST_PG_URL (skipped when unset or unreachable).
#pragma once

#include "jobs/pg_job_store.h"
#include "jobs/sqlite_job_store.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

namespace gpm::test {

// A queued job of scene text `text` (what the store and queue tests submit).
inline jobs::Job makeJob(const std::string& text, int priority = 0,
                         const std::string& name = "job") {
    jobs::Job j;
    j.name = name;
    j.priority = priority;
    j.sceneText = text;
    return j;
}

// URL with its database replaced by `db`.
inline std::string withDatabase(const std::string& url, const std::string& db) {
    auto q = url.find('?');
    std::string base = url.substr(0, q), query = q == std::string::npos ? "" : url.substr(q);
    auto scheme = base.find("://");
    auto slash = base.find('/', scheme + 3);
    return (slash == std::string::npos ? base : base.substr(0, slash)) + "/" + db + query;
}

// One backing store that tests may open several handles (connections) on.
class StoreBacking {
public:
    // "sqlite" or "postgresql". Returns "" when ready, else why it must be skipped.
    std::string setUp(const std::string& kind) {
        m_kind = kind;
        m_dir = std::filesystem::temp_directory_path() / ("gpm_store_" + jobs::newId("t"));
        std::filesystem::create_directories(m_dir);
        if (kind == "sqlite") return "";
        const char* env = std::getenv("GPM_TEST_PG_URL");
        if (!env || !*env) return "GPM_TEST_PG_URL is not set (scripts/pg_test_server.sh start)";
        m_adminUrl = env;
        m_db = "gpm_t_" + jobs::newId("d").substr(1);
        try {
            jobs::PgJobStore::execAdmin(m_adminUrl, "CREATE DATABASE " + m_db);
        } catch (const std::exception& e) {
            m_db.clear();
            return std::string("no PostgreSQL server reachable: ") + e.what();
        }
        m_url = withDatabase(m_adminUrl, m_db);
        jobs::PgJobStore::migrate(m_url);
        return "";
    }
    ~StoreBacking() {
        if (!m_db.empty()) {
            try {
                jobs::PgJobStore::execAdmin(m_adminUrl,
                                            "DROP DATABASE IF EXISTS " + m_db + " WITH (FORCE)");
            } catch (const std::exception&) {
            }
        }
        std::error_code ec;
        std::filesystem::remove_all(m_dir, ec);
    }
    // A new handle; `scratch` picks a separate local folder (another "host").
    std::unique_ptr<jobs::JobStore> open(const std::string& scratch = "") const {
        if (m_kind == "sqlite") return std::make_unique<jobs::SqliteJobStore>(m_dir.string());
        return std::make_unique<jobs::PgJobStore>(m_url, (m_dir / ("host" + scratch)).string());
    }
    const std::string& url() const { return m_url; }
    const std::filesystem::path& dir() const { return m_dir; }

private:
    std::string m_kind, m_adminUrl, m_db, m_url;
    std::filesystem::path m_dir;
};

} // namespace gpm::test
