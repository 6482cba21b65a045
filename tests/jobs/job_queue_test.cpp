// The queue with a fake render: bounded concurrency, priority order, cancel, time limit, shutdown.
#include "core/files.h"
#include "jobs/artifacts.h"
#include "jobs/job_queue.h"
#include "jobs/sqlite_job_store.h"
#include "tests/jobs/fake_backend.h"
#include "tests/jobs/store_test_util.h"
#include "tests/test_util.h"

#include <cstdio>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace fs = std::filesystem;
using namespace gpm::jobs;

using gpm::test::makeJob;
using gpm::test::waitUntil;

namespace {
using gpm::test::TempDir;
} // namespace

TEST(JobQueue, RunsAJobAndWritesItsOutputs) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    auto counters = std::make_shared<gpm::test::FakeCounters>();
    JobQueue queue(store, gpm::test::fakeBackend(counters), {});
    auto id = store.insert(makeJob("width: 8\nheight: 2\nspp: 3")).first.id;
    queue.start();
    ASSERT_TRUE(waitUntil([&] { return store.get(id)->state == JobState::Succeeded; }));
    auto job = store.get(id);
    EXPECT_EQ(job->attempts, 1);
    EXPECT_DOUBLE_EQ(job->rays, 8 * 2 * 3);
    EXPECT_DOUBLE_EQ(job->fraction, 1.0);
    fs::path jd = store.jobDir(id);
    for (const char* f : {kExrFile, kPreviewFile, kStatsJsonFile, kStatsMdFile, kLogFile})
        EXPECT_TRUE(fs::exists(jd / f)) << f;
    std::string log;
    gpm::readFile((jd / kLogFile).string(), log);
    EXPECT_NE(log.find("fake render of"), std::string::npos) << log;
    EXPECT_EQ(queue.metrics().rendersSucceeded, 1);
}

TEST(JobQueue, FailureKeepsTheReason) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    JobQueue queue(store, gpm::test::fakeBackend(std::make_shared<gpm::test::FakeCounters>()), {});
    auto bad = store.insert(makeJob("fail: yes")).first.id;
    auto unparsable = store.insert(makeJob("error: 3 went stale")).first.id;
    queue.start();
    ASSERT_TRUE(waitUntil(
        [&] { return isFinal(store.get(bad)->state) && isFinal(store.get(unparsable)->state); }));
    EXPECT_EQ(store.get(bad)->state, JobState::Failed);
    EXPECT_EQ(store.get(bad)->error, "fake render failure");
    EXPECT_NE(store.get(unparsable)->error.find("went stale"), std::string::npos);
}

TEST(JobQueue, BoundedConcurrencyAndPriorityOrder) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    auto counters = std::make_shared<gpm::test::FakeCounters>();
    QueueOptions opt;
    opt.workers = 2;
    JobQueue queue(store, gpm::test::fakeBackend(counters), opt);
    std::vector<std::string> ids;
    for (int i = 0; i < 6; ++i)
        ids.push_back(
            store.insert(makeJob("sleep: 0.05", i % 3, "p" + std::to_string(i))).first.id);
    queue.start();
    ASSERT_TRUE(waitUntil([&] {
        for (auto& id : ids)
            if (store.get(id)->state != JobState::Succeeded) return false;
        return true;
    }));
    EXPECT_EQ(counters->renders, 6);
    EXPECT_EQ(counters->maxConcurrent, 2);
    // Start times follow priority (2, 2, 1, 1, 0, 0), ties by age.
    std::vector<Job> jobs;
    for (auto& id : ids) jobs.push_back(*store.get(id));
    std::sort(jobs.begin(), jobs.end(),
              [](const Job& a, const Job& b) { return a.startedAt < b.startedAt; });
    for (size_t i = 1; i < jobs.size(); ++i)
        EXPECT_GE(jobs[i - 1].priority, jobs[i].priority) << jobs[i].name;
}

TEST(JobQueue, CancelStopsTheRunningJobAndKeepsItsLog) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    JobQueue queue(store, gpm::test::fakeBackend(std::make_shared<gpm::test::FakeCounters>()), {});
    auto id = store.insert(makeJob("sleep: 30")).first.id;
    auto queuedId = store.insert(makeJob("sleep: 30")).first.id;
    queue.start();
    ASSERT_TRUE(waitUntil([&] { return store.get(id)->state == JobState::Running; }));
    EXPECT_EQ(queue.cancel(queuedId), JobQueue::CancelResult::Canceled);
    auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(queue.cancel(id), JobQueue::CancelResult::Canceling);
    // The outcome, not the latency: the job ends canceled, not succeeded after its 30 s sleep
    // (the wait only catches a hang).
    ASSERT_TRUE(waitUntil([&] { return isFinal(store.get(id)->state); }, 60));
    EXPECT_EQ(store.get(id)->state, JobState::Canceled);
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[ metric ] cancel took %.3f s (the job sleeps 30 s)\n", dt);
    std::string log;
    ASSERT_TRUE(gpm::readFile((fs::path(store.jobDir(id)) / kLogFile).string(), log));
    EXPECT_NE(log.find("fake render of"), std::string::npos);
    EXPECT_NE(log.find("canceled"), std::string::npos);
    EXPECT_FALSE(fs::exists(fs::path(store.jobDir(id)) / kExrFile));
    EXPECT_EQ(queue.cancel(id), JobQueue::CancelResult::AlreadyFinal);
    EXPECT_EQ(queue.cancel("jmissing"), JobQueue::CancelResult::NotFound);
}

TEST(JobQueue, TimeLimitFailsTheJobWithTheReason) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    QueueOptions opt;
    opt.timeLimitSeconds = 0.3;
    JobQueue queue(store, gpm::test::fakeBackend(std::make_shared<gpm::test::FakeCounters>()), opt);
    auto slow = store.insert(makeJob("sleep: 30")).first.id;
    Job shortLimit = makeJob("sleep: 30");
    shortLimit.timeLimit = 0.1;
    auto slow2 = store.insert(shortLimit).first.id;
    queue.start();
    ASSERT_TRUE(waitUntil([&] { return isFinal(store.get(slow2)->state); }, 60));
    ASSERT_TRUE(waitUntil([&] { return isFinal(store.get(slow)->state); }, 60));
    auto j = store.get(slow);
    EXPECT_EQ(j->state, JobState::Failed);
    EXPECT_EQ(j->error, "time limit of 0.3 s exceeded");
    // The job's own limit wins over the queue's, and it was stopped, not run to its 30 s end.
    auto j2 = store.get(slow2);
    EXPECT_EQ(j2->state, JobState::Failed);
    EXPECT_EQ(j2->error, "time limit of 0.1 s exceeded");
    EXPECT_LT(j2->finishedAt - j2->startedAt, 30.0);
}

TEST(JobQueue, StopRequeuesTheRunningJobAndRestartFinishesIt) {
    TempDir dir;
    SqliteJobStore store(dir.path.string());
    std::string id;
    {
        JobQueue queue(store, gpm::test::fakeBackend(std::make_shared<gpm::test::FakeCounters>()),
                       {});
        id = store.insert(makeJob("sleep: 2")).first.id; // outlasts a stall before stop()
        queue.start();
        ASSERT_TRUE(waitUntil([&] { return store.get(id)->state == JobState::Running; }));
        queue.stop();
        EXPECT_EQ(store.get(id)->state, JobState::Queued);
        EXPECT_EQ(store.get(id)->attempts, 0);
    }
    JobQueue queue(store, gpm::test::fakeBackend(std::make_shared<gpm::test::FakeCounters>()), {});
    queue.start();
    ASSERT_TRUE(waitUntil([&] { return store.get(id)->state == JobState::Succeeded; }));
    EXPECT_EQ(store.get(id)->attempts, 1);
}
