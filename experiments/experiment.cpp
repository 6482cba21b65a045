// Scene overrides of an experiment run, applied and described.
#include "experiments/experiment.h"

#include "experiments/table.h"

#include <algorithm>

namespace gpm {

void SceneOverrides::apply(SceneDesc& s, uint32_t ptSppValue) const {
    if (integrator) s.render.integrator = *integrator;
    if (ptSpp) s.render.spp = ptSppValue;
    if (validFraction) s.render.grouping.validFraction = *validFraction;
    if (causticPhotons) s.render.photons.caustic = *causticPhotons;
    if (globalPhotons) s.render.photons.global = *globalPhotons;
    if (areaLightSize)
        for (LightDesc& l : s.lights)
            if (l.type == LightType::Area) l.size = {*areaLightSize, *areaLightSize, 0.0f};
    if (causticAov &&
        std::find(s.render.aovs.begin(), s.render.aovs.end(), Aov::Caustic) == s.render.aovs.end())
        s.render.aovs.push_back(Aov::Caustic);
    if (withoutPointLights)
        s.lights.erase(
            std::remove_if(s.lights.begin(), s.lights.end(),
                           [](const LightDesc& l) { return l.type == LightType::Point; }),
            s.lights.end());
}

std::vector<std::string> SceneOverrides::describe(uint32_t ptSppValue) const {
    std::vector<std::string> out;
    if (integrator) out.push_back(std::string("render.integrator=") + toString(*integrator));
    if (ptSpp) out.push_back("render.spp=" + std::to_string(ptSppValue));
    if (validFraction)
        out.push_back("render.grouping.valid_fraction=" + fmtNumber(*validFraction, 6));
    if (causticPhotons) out.push_back("render.photons.caustic=" + std::to_string(*causticPhotons));
    if (globalPhotons) out.push_back("render.photons.global=" + std::to_string(*globalPhotons));
    if (areaLightSize) out.push_back("lights.area.size=" + fmtNumber(*areaLightSize, 6));
    if (causticAov) out.push_back("render.aovs+=caustic");
    if (withoutPointLights) out.push_back("lights.point=none");
    return out;
}

MeasureSpec measure(std::string name, std::vector<std::string> runs, std::string reference,
                    std::string key, double target) {
    return {std::move(name), std::move(runs), std::move(reference), std::move(key), target};
}

namespace {
Comparison compare(std::string label, std::string lhs, Relation rel, std::string rhs,
                   double factor) {
    Comparison c;
    c.label = std::move(label), c.lhs = std::move(lhs), c.relation = rel;
    c.rhs = std::move(rhs), c.factor = factor;
    return c;
}
} // namespace

Comparison less(std::string label, std::string lhs, std::string rhs, double factor) {
    return compare(std::move(label), std::move(lhs), Relation::Less, std::move(rhs), factor);
}
Comparison greater(std::string label, std::string lhs, std::string rhs, double factor) {
    return compare(std::move(label), std::move(lhs), Relation::Greater, std::move(rhs), factor);
}
Comparison below(std::string label, std::string lhs, double value) {
    return compare(std::move(label), std::move(lhs), Relation::Less, "", value);
}
Comparison above(std::string label, std::string lhs, double value) {
    return compare(std::move(label), std::move(lhs), Relation::Greater, "", value);
}
Comparison between(std::string label, std::string lhs, double low, double high) {
    Comparison c = compare(std::move(label), std::move(lhs), Relation::Between, "", 1);
    c.low = low, c.high = high;
    return c;
}
Comparison narrower(std::string label, std::string lhs, std::string rhs) {
    Comparison c = less(std::move(label), std::move(lhs), std::move(rhs));
    c.beyondErrors = true;
    return c;
}

ExpectedFinding expect(std::string title, std::string claim, std::string evidence,
                       std::vector<Comparison> checks, std::string whenNot) {
    ExpectedFinding f;
    f.title = std::move(title), f.claim = std::move(claim), f.evidence = std::move(evidence);
    f.checks = std::move(checks), f.whenNot = std::move(whenNot);
    return f;
}

const RunSpec* ExperimentSuite::run(const std::string& id) const {
    for (const RunSpec& r : runs)
        if (r.id == id) return &r;
    return nullptr;
}

} // namespace gpm
