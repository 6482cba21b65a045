// `gpm study SCENE --methods pt,pm,gpm --budgets 1,2,4,8 -o DIR [--reference REF.exr]`: error
// against time of each method at rising budgets (experiments/study.h), as tables and plots.
#include "cli/commands.h"
#include "experiments/study.h"

#include <cstdio>
#include <map>
#include <memory>

namespace gpm::cli {
namespace {

int runStudyCommand(StudyOptions o) {
    o.log = [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
    StudyResult r = runStudy(o);
    if (!r.error.empty()) std::fprintf(stderr, "gpm: %s\n", r.error.c_str());
    if (r.status != 0) return r.status;
    std::printf("%s\nwrote %s/study.md, study.csv, study.json, study_rmse.png, study_rmse.svg\n",
                r.report.toMarkdown().c_str(), o.outDir.c_str());
    return 0;
}

} // namespace

void addStudyCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<StudyOptions>();
    CLI::App* cmd = app.add_subcommand(
        "study", "Error against time of pt, pm and gpm at rising budgets (tables and plots)");
    cmd->add_option("scene", args->scene, "scene file")->required();
    cmd->add_option("--methods", args->methods,
                    "comma-separated: pt,pm,gpm; a method with +adaptive (pt+adaptive) samples "
                    "adaptively (render.adaptive), the others uniformly")
        ->delimiter(',');
    cmd->add_option("--budgets", args->budgets, "comma-separated budgets (see --budget-mode)")
        ->delimiter(',');
    static const std::map<std::string, StudyOptions::Mode> modes = {
        {"passes", StudyOptions::Mode::Passes},
        {"seconds", StudyOptions::Mode::Seconds},
        {"scaled", StudyOptions::Mode::Scaled}};
    cmd->add_option("--budget-mode", args->mode,
                    "passes (default): one progressive render per method, budget b = its first b "
                    "passes; seconds: budget b = the passes done within b s; scaled: a render per "
                    "budget with b x the samples and photons")
        ->transform(CLI::CheckedTransformer(modes, CLI::ignore_case).description(""))
        ->option_text("passes|seconds|scaled");
    cmd->add_option("-o,--output", args->outDir, "output folder (created if missing)");
    cmd->add_option("--reference", args->reference,
                    "reference EXR (default: a pt render cached in the output folder)");
    cmd->add_option("--reference-spp", args->referenceSpp,
                    "spp of the made reference (default 4 × the largest pt budget)");
    cmd->add_option("--pt-spp", args->ptSpp, "pt samples per pixel per budget unit (default 1)");
    cmd->add_option("--photons", args->photons,
                    "pm/gpm caustic photons per budget unit (default: the scene's / 8)");
    cmd->add_option(
        "--photon-spp", args->photonSpp,
        "pm/gpm samples per pixel per budget unit (default: the scene's spp throughout)");
    cmd->add_option("--scale", args->scale, "resolution × F, photon counts × F² (default 1)")
        ->check(CLI::Range(0.01, 4.0));
    cmd->add_option("--threads", args->threads, "worker threads (0 = all cores)");
    cmd->add_flag("--caustic-focus", args->causticFocus,
                  "caustic region: only its largest connected part (a single focus, e.g. the "
                  "glass sphere), as gpm reproduce takes it");
    cmd->add_option("--allow-paths", args->allowPaths, "extra folder scene files may reference")
        ->allow_extra_args(false);
    cmd->callback([args, &exitCode] { exitCode = runStudyCommand(*args); });
}

} // namespace gpm::cli
