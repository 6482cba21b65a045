// The explicit integrator factory table: one row per integrator kind linked into this build.
#include "engine/integrators/gpm/gpm_integrator.h"
#include "engine/integrators/integrator.h"
#include "engine/integrators/pm/pm_integrator.h"

#include <stdexcept>
#include <string>

namespace gpm {

namespace {
struct IntegratorEntry {
    IntegratorKind kind;
    std::unique_ptr<Integrator> (*make)();
};

// Add a row per integrator (declare its make function in integrator.h).
const IntegratorEntry kIntegrators[] = {
    {IntegratorKind::Pt, makePathTracer},
    {IntegratorKind::Pm, makePhotonMapIntegrator},
    {IntegratorKind::Gpm, makeGpmIntegrator},
};
} // namespace

std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind) {
    for (const auto& e : kIntegrators)
        if (e.kind == kind) return e.make();
    throw std::runtime_error(std::string("integrator ") + toString(kind) +
                             " is not available in this build");
}

} // namespace gpm
