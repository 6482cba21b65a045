// Start-up: `gpm --help` and `gpm validate` of a scene without an image file never load
// OpenImageIO (the dynamic loader's own log, LD_DEBUG=files, lists every library it maps); a
// scene with an environment map loads it through the plugin; a missing plugin is a clear error.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace {

struct StartupRun {
    int status = -1;
    std::string output; // stdout and stderr, with the loader's log
};

StartupRun runGpmLogged(const std::string& env, const std::string& args) {
    const std::string cmd =
        env + " LD_DEBUG=files " + std::string(GPM_BINARY) + " " + args + " 2>&1";
    StartupRun r;
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    while (p && std::fgets(buf, sizeof buf, p)) r.output += buf;
    const int st = p ? pclose(p) : -1;
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

bool mentions(const StartupRun& r, const std::string& s) {
    return r.output.find(s) != std::string::npos;
}

const std::string kScenes = std::string(GPM_SOURCE_DIR) + "/scenes/";

} // namespace

TEST(StartupCli, HelpAndValidateDoNotLoadOpenImageIO) {
    const StartupRun help = runGpmLogged("", "--help");
    EXPECT_EQ(help.status, 0) << help.output;
    EXPECT_TRUE(mentions(help, "libc.so")) << "the loader's log is missing:\n" << help.output;
    EXPECT_FALSE(mentions(help, "libOpenImageIO")) << help.output;
    EXPECT_FALSE(mentions(help, "libgpm_oiio")) << help.output;

    const StartupRun validate = runGpmLogged("", "validate " + kScenes + "brilliant.yaml");
    EXPECT_EQ(validate.status, 0) << validate.output;
    EXPECT_TRUE(mentions(validate, "brilliant.yaml: OK")) << validate.output;
    EXPECT_FALSE(mentions(validate, "libOpenImageIO")) << validate.output;
}

TEST(StartupCli, AnEnvironmentMapLoadsThePlugin) {
    const StartupRun r = runGpmLogged("", "validate " + kScenes + "sky.yaml");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(mentions(r, "libgpm_oiio.so")) << r.output;
    EXPECT_TRUE(mentions(r, "libOpenImageIO")) << r.output;
}

TEST(StartupCli, AMissingPluginIsAClearError) {
    const StartupRun r = runGpmLogged("GPM_IMAGE_PLUGIN=/no/such/libgpm_oiio.so",
                                      "validate " + kScenes + "sky.yaml");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_TRUE(mentions(r, "cannot load the image plugin")) << r.output;
    EXPECT_TRUE(mentions(r, "/no/such/libgpm_oiio.so: ")) << r.output; // the path and dlerror()
    // Scenes without image files still validate.
    const StartupRun ok = runGpmLogged("GPM_IMAGE_PLUGIN=/no/such/libgpm_oiio.so",
                                       "validate " + kScenes + "brilliant.yaml");
    EXPECT_EQ(ok.status, 0) << ok.output;
}
