// The SQLite job store: persistence across reopen, idempotency, claim order, recovery, catalogs.
#include "core/files.h"
#include "jobs/artifacts.h"
#include "jobs/sqlite_job_store.h"
#include "tests/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

namespace fs = std::filesystem;
using namespace gpm::jobs;

namespace {
using gpm::test::TempDir;
Job namedJob(const std::string& name, int priority = 0) {
    Job j;
    j.name = name;
    j.priority = priority;
    j.sceneText = "scene of " + name;
    return j;
}
} // namespace

TEST(JobStore, InsertGetAndReopen) {
    TempDir dir;
    std::string id;
    {
        SqliteJobStore store(dir.path.string());
        Job j = namedJob("first", 3);
        j.files = {"meshes/a.ply", "b.obj"};
        auto [job, created] = store.insert(j);
        EXPECT_TRUE(created);
        EXPECT_TRUE(isValidId(job.id));
        id = job.id;
    }
    SqliteJobStore store(dir.path.string());
    auto job = store.get(id);
    ASSERT_TRUE(job);
    EXPECT_EQ(job->name, "first");
    EXPECT_EQ(job->priority, 3);
    EXPECT_EQ(job->state, JobState::Queued);
    EXPECT_EQ(job->sceneText, "scene of first");
    EXPECT_EQ(job->files, (std::vector<std::string>{"meshes/a.ply", "b.obj"}));
    EXPECT_EQ(store.resolveBaseDir(*job), (dir.path / "jobs" / id / "input").string());
    EXPECT_FALSE(store.get("jnothere"));
    EXPECT_TRUE(fs::exists(dir.path / "gpm.sqlite"));
}

TEST(JobStore, IdempotencyKeyReturnsTheSameJob) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    Job j = namedJob("a");
    j.idempotencyKey = "key-1";
    auto [first, c1] = store.insert(j);
    auto [second, c2] = store.insert(j);
    EXPECT_TRUE(c1);
    EXPECT_FALSE(c2);
    EXPECT_EQ(first.id, second.id);
    EXPECT_EQ(store.list(std::nullopt, 100, 0).total, 1);
    j.idempotencyKey = "key-2";
    EXPECT_TRUE(store.insert(j).second);
    EXPECT_EQ(store.list(std::nullopt, 100, 0).total, 2);
}

TEST(JobStore, ClaimsByPriorityThenAge) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    auto low1 = store.insert(namedJob("low1", 0)).first;
    auto high = store.insert(namedJob("high", 5)).first;
    auto low2 = store.insert(namedJob("low2", 0)).first;
    auto mid = store.insert(namedJob("mid", 1)).first;
    std::vector<std::string> order;
    while (auto j = store.claimNext()) {
        EXPECT_EQ(j->state, JobState::Running);
        EXPECT_EQ(j->attempts, 1);
        order.push_back(j->name);
    }
    EXPECT_EQ(order, (std::vector<std::string>{"high", "mid", "low1", "low2"}));
    EXPECT_EQ(store.countByState()[JobState::Running], 4);
    EXPECT_TRUE(store.finish(low1.id, JobState::Succeeded, "", 1.5, 100));
    EXPECT_FALSE(store.finish(low1.id, JobState::Failed, "twice")); // only from running
    auto done = store.get(low1.id);
    EXPECT_EQ(done->state, JobState::Succeeded);
    EXPECT_DOUBLE_EQ(done->renderSeconds, 1.5);
    EXPECT_GT(done->finishedAt, 0);
    (void)high, (void)low2, (void)mid;
}

TEST(JobStore, ListFiltersAndPages) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    for (int i = 0; i < 7; ++i) store.insert(namedJob("j" + std::to_string(i)));
    store.claimNext();
    auto page = store.list(JobState::Queued, 4, 0);
    EXPECT_EQ(page.total, 6);
    ASSERT_EQ(page.jobs.size(), 4u);
    EXPECT_EQ(page.jobs[0].name, "j6"); // newest first
    auto rest = store.list(JobState::Queued, 4, 4);
    EXPECT_EQ(rest.jobs.size(), 2u);
    std::set<std::string> names;
    for (auto& j : page.jobs) names.insert(j.name);
    for (auto& j : rest.jobs) names.insert(j.name);
    EXPECT_EQ(names.size(), 6u);
    EXPECT_EQ(store.list(JobState::Running, 10, 0).jobs.at(0).name, "j0");
}

TEST(JobStore, CancelQueuedOnly) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    auto a = store.insert(namedJob("a")).first;
    auto b = store.insert(namedJob("b")).first;
    store.claimNext(); // a runs
    EXPECT_FALSE(store.cancelQueued(a.id, "x"));
    EXPECT_TRUE(store.cancelQueued(b.id, "by test"));
    EXPECT_EQ(store.get(b.id)->state, JobState::Canceled);
    EXPECT_EQ(store.get(b.id)->error, "by test");
}

TEST(JobStore, RecoverRequeuesThenFailsPastTheAttemptLimit) {
    TempDir dir;
    std::string id;
    {
        SqliteJobStore store(dir.path.string());
        id = store.insert(namedJob("dies")).first.id;
        ASSERT_TRUE(store.claimNext()); // attempt 1, then the "process dies"
    }
    for (int attempt = 2; attempt <= 3; ++attempt) {
        SqliteJobStore store(dir.path.string());
        EXPECT_EQ(store.recover(3), 1);
        EXPECT_EQ(store.get(id)->state, JobState::Queued);
        auto j = store.claimNext();
        ASSERT_TRUE(j);
        EXPECT_EQ(j->attempts, attempt);
    }
    SqliteJobStore store(dir.path.string());
    EXPECT_EQ(store.recover(3), 1);
    auto j = store.get(id);
    EXPECT_EQ(j->state, JobState::Failed);
    EXPECT_NE(j->error.find("attempt limit"), std::string::npos) << j->error;
    EXPECT_EQ(store.recover(3), 0);
}

TEST(JobStore, RequeueDoesNotCountTheAttempt) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    auto id = store.insert(namedJob("a")).first.id;
    store.claimNext();
    EXPECT_TRUE(store.requeue(id));
    EXPECT_EQ(store.get(id)->attempts, 0);
    EXPECT_EQ(store.get(id)->state, JobState::Queued);
}

TEST(JobStore, CatalogWithItems) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    Catalog c;
    c.name = "cuts";
    c.idempotencyKey = "cat-key";
    c.sceneText = "catalog: cuts";
    std::vector<Job> items = {namedJob("cuts-a"), namedJob("cuts-b")};
    auto [cat, created] = store.insertCatalog(c, items);
    EXPECT_TRUE(created);
    EXPECT_FALSE(store.insertCatalog(c, items).second);
    auto got = store.catalogItems(cat.id);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].name, "cuts-a");
    EXPECT_EQ(got[1].catalogId, cat.id);
    EXPECT_EQ(store.resolveBaseDir(got[0]), (dir.path / "catalogs" / cat.id / "input").string());
    EXPECT_EQ(store.getCatalog(cat.id)->name, "cuts");
    EXPECT_EQ(store.list(std::nullopt, 10, 0).total, 2);
}

TEST(JobStore, RefusesANewerSchema) {
    TempDir dir;
    { SqliteJobStore store(dir.path.string()); }
    // Bump the schema version as a future gpm would.
    std::string cmd =
        "sqlite3 '" + (dir.path / "gpm.sqlite").string() + "' 'PRAGMA user_version=9'";
    if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "sqlite3 shell not available";
    EXPECT_THROW(SqliteJobStore(dir.path.string()), std::runtime_error);
}

TEST(Artifacts, SafeRelativePath) {
    EXPECT_EQ(safeRelativePath("bunny.ply"), "bunny.ply");
    EXPECT_EQ(safeRelativePath("meshes/./bunny.ply"), "meshes/bunny.ply");
    EXPECT_EQ(safeRelativePath("../etc/passwd"), "");
    EXPECT_EQ(safeRelativePath("a/../../b"), "");
    EXPECT_EQ(safeRelativePath("/etc/passwd"), "");
    EXPECT_EQ(safeRelativePath("a\\b"), "");
    EXPECT_EQ(safeRelativePath(".hidden"), "");
    EXPECT_EQ(safeRelativePath(""), "");
}

TEST(Artifacts, AtomicWriteLeavesNoTemporary) {
    TempDir dir;
    auto p = (dir.path / "sub" / "f.txt").string();
    writeFileAtomic(p, "hello");
    std::string s;
    ASSERT_TRUE(gpm::readFile(p, s));
    EXPECT_EQ(s, "hello");
    EXPECT_FALSE(fs::exists(p + ".tmp"));
}

// A data folder written by the schema-1 gpm (no lease columns) opens, migrates and keeps its jobs.
TEST(JobStore, MigratesASchema1Database) {
    TempDir dir;
    std::string file = (dir.path / "gpm.sqlite").string();
    std::string sql =
        "CREATE TABLE jobs (seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE,"
        " name TEXT NOT NULL, priority INTEGER NOT NULL, state TEXT NOT NULL,"
        " phase TEXT NOT NULL DEFAULT '', fraction REAL NOT NULL DEFAULT 0,"
        " created_at REAL NOT NULL, started_at REAL NOT NULL DEFAULT 0,"
        " finished_at REAL NOT NULL DEFAULT 0, attempts INTEGER NOT NULL DEFAULT 0,"
        " error TEXT NOT NULL DEFAULT '', scene_text TEXT NOT NULL,"
        " files TEXT NOT NULL DEFAULT '[]', base_dir TEXT NOT NULL, idempotency_key TEXT UNIQUE,"
        " catalog_id TEXT NOT NULL DEFAULT '', render_seconds REAL NOT NULL DEFAULT 0,"
        " rays REAL NOT NULL DEFAULT 0, time_limit REAL NOT NULL DEFAULT 0);"
        "CREATE TABLE catalogs (id TEXT PRIMARY KEY, name TEXT NOT NULL, created_at REAL NOT "
        "NULL, idempotency_key TEXT UNIQUE, scene_text TEXT NOT NULL);"
        "INSERT INTO jobs (id, name, priority, state, created_at, attempts, scene_text, base_dir)"
        " VALUES ('j00000000000000aa', 'old', 0, 'running', 1, 1, 'x', "
        "'jobs/j00000000000000aa/input');"
        "PRAGMA user_version=1;";
    std::string cmd = "sqlite3 '" + file + "' \"" + sql + "\"";
    if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "sqlite3 shell not available";
    SqliteJobStore store(dir.path.string());
    EXPECT_EQ(store.recover(3), 1); // the old process died while it rendered
    auto j = store.get("j00000000000000aa");
    ASSERT_TRUE(j);
    EXPECT_EQ(j->state, JobState::Queued);
    auto claimed = store.claimNext("w", 30);
    ASSERT_TRUE(claimed);
    EXPECT_FALSE(claimed->leaseToken.empty());
    EXPECT_TRUE(store.finish(claimed->id, JobState::Succeeded, "", 0, 0, claimed->leaseToken));
}
