// Scenes built in code for the engine tests (no parser needed): materials, objects and lights.
#pragma once

#include "scenedesc/scene_desc.h"
#include "sceneformat/primitives.h"

#include <memory>
#include <string>

namespace gpm::test {

inline MaterialDesc matte(const std::string& name, float albedo) {
    MaterialDesc m;
    m.name = name;
    m.type = MaterialType::Matte;
    m.color = Vec3f(albedo);
    return m;
}

inline MaterialDesc mirror(const std::string& name, float r) {
    MaterialDesc m;
    m.name = name;
    m.type = MaterialType::Mirror;
    m.color = Vec3f(r);
    return m;
}

inline MaterialDesc glass(const std::string& name, double ior, Vec3f absorption = {0, 0, 0}) {
    MaterialDesc m;
    m.name = name;
    m.type = MaterialType::Dielectric;
    m.color = Vec3f(1.0f);
    m.ior.kind = IorDesc::Kind::Constant;
    m.ior.constant = ior;
    m.absorption = absorption;
    return m;
}

// Diamond, Sellmeier (λ in µm): n² = 1 + 4.3356λ²/(λ² − 0.1060²) + 0.3306λ²/(λ² − 0.1750²).
inline MaterialDesc diamond(const std::string& name = "diamond") {
    MaterialDesc m;
    m.name = name;
    m.type = MaterialType::Dielectric;
    m.color = Vec3f(1.0f);
    m.ior.kind = IorDesc::Kind::Sellmeier;
    m.ior.sellmeierB = {4.3356, 0.3306};
    m.ior.sellmeierC = {0.1060 * 0.1060, 0.1750 * 0.1750};
    return m;
}

inline int addMaterial(SceneDesc& s, const MaterialDesc& m) {
    s.materials.push_back(m);
    return int(s.materials.size() - 1);
}

inline ObjectDesc& addMesh(SceneDesc& s, MeshData mesh, int material, ObjectType type) {
    ObjectDesc o;
    o.type = type;
    o.materialIndex = uint32_t(material);
    o.material = s.materials[size_t(material)].name;
    o.mesh = std::make_shared<const MeshData>(std::move(mesh));
    s.objects.push_back(std::move(o));
    return s.objects.back();
}

inline ObjectDesc& addQuad(SceneDesc& s, std::array<Vec3f, 4> v, int material) {
    return addMesh(s, makeQuad(v), material, ObjectType::Quad);
}

// A square floor in the y = 0 plane facing +y, half-size h.
inline ObjectDesc& addFloor(SceneDesc& s, float h, int material, float y = 0) {
    return addQuad(s, {Vec3f(-h, y, -h), Vec3f(-h, y, h), Vec3f(h, y, h), Vec3f(h, y, -h)},
                   material);
}

inline ObjectDesc& addBox(SceneDesc& s, Vec3f lo, Vec3f hi, int material) {
    return addMesh(s, makeBox(lo, hi), material, ObjectType::Box);
}

inline ObjectDesc& addSphere(SceneDesc& s, Vec3f c, float r, uint32_t sub, int material) {
    return addMesh(s, makeSphere(c, r, sub), material, ObjectType::Sphere);
}

// A diamond ball (radius 0.3) resting on a grey 0.8 floor (half-size 4): the stone of the
// spectral tests, lit and framed by each test.
inline void addDiamondBallOnFloor(SceneDesc& s) {
    int floor = addMaterial(s, matte("floor", 0.8f));
    int stone = addMaterial(s, diamond());
    addFloor(s, 4, floor);
    addSphere(s, Vec3f(0, 0.3f, 0), 0.3f, 3, stone);
}

inline LightDesc pointLight(Vec3f pos, float power, Vec3f color = {1, 1, 1}) {
    LightDesc l;
    l.type = LightType::Point;
    l.position = pos;
    l.power = power;
    l.color = color;
    return l;
}

inline LightDesc areaLight(Vec3f center, Vec3f size, Vec3f normal, float power) {
    LightDesc l;
    l.type = LightType::Area;
    l.center = center;
    l.size = size;
    l.normal = normal;
    l.power = power;
    return l;
}

inline SceneDesc baseScene(uint32_t w, uint32_t h, uint32_t spp) {
    SceneDesc s;
    s.name = "test";
    s.render.integrator = IntegratorKind::Pt;
    s.render.width = w;
    s.render.height = h;
    s.render.spp = spp;
    s.render.seed = 7;
    return s;
}

// Mean of the image's RGB over a pixel rectangle.
template <typename Img> Vec3f meanRgb(const Img& img, int x0, int y0, int x1, int y1) {
    Vec3d s(0, 0, 0);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) s += Vec3d(img.at(x, y));
    double n = double(x1 - x0) * double(y1 - y0);
    return Vec3f(s / n);
}

} // namespace gpm::test
