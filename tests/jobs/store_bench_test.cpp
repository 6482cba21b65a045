// One PostgreSQL store drained by one worker and by two: every job must finish exactly once
// (asserted); the throughput of each is printed, not asserted (timings belong in reports):
//   GPM_TEST_PG_URL=$(scripts/pg_test_server.sh start) build/tests/jobs_tests
//     --gtest_filter='*StoreThroughput*'   (scripts/test.sh sets the URL; skipped without it)
// Each "worker" is a JobQueue with its own connection and scratch folder, as a host would be.
#include "jobs/job_queue.h"
#include "tests/jobs/fake_backend.h"
#include "tests/jobs/store_test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

using namespace gpm::jobs;

namespace {

std::string benchScene(int seed, bool big) {
    return std::string("version: 1\nname: bench\nrender: {integrator: pt, ") +
           (big ? "width: 64, height: 64, spp: 64" : "width: 32, height: 32, spp: 16") +
           ", max_depth: 6, seed: " + std::to_string(seed) +
           "}\ncamera: {from: [0, 1, 3.9], to: [0, 1, 0], up: [0, 1, 0], fov: 38}\n"
           "materials:\n  wall: {type: matte, color: 0.5}\n  glass: {type: dielectric, ior: "
           "1.5}\nlights:\n  - {type: area, center: [0, 1.99, 0], size: [0.5, 0.5], normal: [0, "
           "-1, 0], color: 1, power: 40}\nobjects:\n  - {id: floor, type: quad, material: wall, "
           "vertices: [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]]}\n  - {id: ball, type: "
           "sphere, material: glass, center: [0, 0.45, 0], radius: 0.45, subdivisions: 2}\n";
}

struct Drained {
    double seconds = -1;
    int64_t succeeded = 0, other = 0; // jobs in any other state at the end
    int maxAttempts = 0;
    bool finished = false; // all succeeded before the deadline
};

// Drains `jobs` jobs with `workers` queues of one render slot each (at most 300 s).
Drained run(RenderBackend backend, int workers, int jobs, bool fake, bool big) {
    Drained d;
    gpm::test::StoreBacking backing;
    std::string why = backing.setUp("postgresql");
    if (!why.empty()) return d;
    auto store = backing.open();
    for (int i = 0; i < jobs; ++i) {
        Job j;
        j.name = "b" + std::to_string(i);
        j.sceneText = fake ? "sleep: 0" : benchScene(i, big);
        store->insert(j);
    }
    std::vector<std::unique_ptr<JobStore>> stores;
    std::vector<std::unique_ptr<JobQueue>> queues;
    QueueOptions opt;
    opt.workers = 1;
    auto t0 = std::chrono::steady_clock::now();
    for (int w = 0; w < workers; ++w) {
        stores.push_back(backing.open(std::to_string(w)));
        queues.push_back(std::make_unique<JobQueue>(*stores.back(), backend, opt));
        queues.back()->start();
    }
    auto deadline = t0 + std::chrono::seconds(300);
    while (store->countByState()[JobState::Succeeded] < jobs &&
           std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (auto& q : queues) q->stop();
    for (auto& [state, n] : store->countByState())
        (state == JobState::Succeeded ? d.succeeded : d.other) += n;
    for (const Job& j : store->list(std::nullopt, jobs + 10, 0).jobs)
        d.maxAttempts = std::max(d.maxAttempts, j.attempts);
    d.finished = d.succeeded == jobs;
    return d;
}

TEST(StoreThroughput, OneAndTwoWorkersFinishEveryJobExactlyOnce) {
    const char* env = std::getenv("GPM_TEST_PG_URL");
    if (!env || !*env) GTEST_SKIP() << "GPM_TEST_PG_URL is not set";
    struct Case {
        const char* what;
        bool fake;
        int jobs;
    };
    // (The fake backend is not used: its render sleeps in steps, which would measure the sleep.)
    for (Case c :
         {Case{"32x32 pt 16 spp renders", false, 40}, Case{"64x64 pt 64 spp renders", false, 20}}) {
        RenderBackend backend =
            c.fake ? gpm::test::fakeBackend(std::make_shared<gpm::test::FakeCounters>())
                   : engineBackend();
        bool big = c.jobs == 20;
        if (std::getenv("GPM_SANITIZED")) c.jobs /= 4; // the same check, fewer renders
        Drained one = run(backend, 1, c.jobs, c.fake, big);
        Drained two = run(backend, 2, c.jobs, c.fake, big);
        for (const Drained* d : {&one, &two}) {
            EXPECT_TRUE(d->finished) << c.what << ": " << d->succeeded << " of " << c.jobs;
            EXPECT_EQ(d->other, 0) << c.what << ": jobs left in another state";
            EXPECT_EQ(d->maxAttempts, 1) << c.what << ": a job ran twice";
        }
        std::printf("[ metric ] %s, %d jobs: 1 worker %.2f s (%.1f jobs/s), 2 workers %.2f s "
                    "(%.1f jobs/s), speed-up %.2fx\n",
                    c.what, c.jobs, one.seconds, c.jobs / one.seconds, two.seconds,
                    c.jobs / two.seconds, one.seconds / two.seconds);
    }
}

} // namespace
