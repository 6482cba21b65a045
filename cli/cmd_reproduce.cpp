// `gpm reproduce -o DIR [--scale F] [--results PATH] [--scenes DIR] [--pt-spp N]`: renders the
// dissertation's chapter 5 and 6 experiments (experiments/dissertation.h), measures each finding
// and writes a results page (Markdown and JSON) with small images and plots. Resumable: renders
// whose outputs match the scene hash are reused.
#include "cli/commands.h"
#include "experiments/reproduce.h"

#include <cstdio>
#include <memory>

namespace gpm::cli {
namespace {

int runReproduceCommand(ReproduceOptions o) {
    o.log = [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
    ReproduceResult r = reproduceDissertation(o);
    if (r.status == 2) {
        std::fprintf(stderr, "gpm: %s\n", r.error.c_str());
        return 2;
    }
    std::printf("wrote %s and %s (images in %s)\n", r.markdownPath.c_str(), r.jsonPath.c_str(),
                r.imageDir.c_str());
    return r.status;
}

} // namespace

void addReproduceCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<ReproduceOptions>();
    CLI::App* cmd = app.add_subcommand(
        "reproduce",
        "Render the dissertation's experiments and write a results page with measurements");
    cmd->add_option("-o,--output", args->outDir, "output folder for the renders");
    cmd->add_option("--results", args->results,
                    "results page path (default OUT/results.md; the JSON beside it)");
    cmd->add_option("--scenes", args->scenes, "folder of the dissertation scenes");
    cmd->add_option("--scale", args->scale, "resolution × F, photon counts × F² (default 1 = full)")
        ->check(CLI::Range(0.01, 4.0));
    cmd->add_option("--pt-spp", args->ptSpp, "spp of the path-traced renders (default 64)");
    cmd->add_option("--commit", args->commit,
                    "commit of the gpm binary that renders, named on the results page");
    cmd->add_option("--generator", args->generator,
                    "commit of the binary writing the page, when it rewrites stored renders made "
                    "by --commit");
    cmd->add_option("--threads", args->threads, "worker threads (0 = all cores)");
    cmd->add_option("--only", args->only, "render only these run ids (comma-separated)")
        ->delimiter(',');
    cmd->callback([args, &exitCode] { exitCode = runReproduceCommand(*args); });
}

} // namespace gpm::cli
