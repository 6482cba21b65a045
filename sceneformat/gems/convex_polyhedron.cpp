// Half-space intersection for the gem cuts: vertices from plane triples, faces from the vertices
// on each plane, then a quality-aware triangulation of each convex face.
#include "sceneformat/gems/convex_polyhedron.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

namespace gpm::gems {

FacetPlane planeThrough(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& inside,
                        std::string kind, int expectedVertices) {
    Vec3d n = normalize(cross(b - a, c - a));
    double d = dot(n, a);
    if (dot(n, inside) > d) {
        n = -n;
        d = -d;
    }
    return {n, d, std::move(kind), expectedVertices};
}

bool intersect3(const FacetPlane& a, const FacetPlane& b, const FacetPlane& c, Vec3d& out) {
    Vec3d bc = cross(b.n, c.n);
    double det = dot(a.n, bc);
    if (std::abs(det) < 1e-9) return false;
    out = (bc * a.d + cross(c.n, a.n) * b.d + cross(a.n, b.n) * c.d) / det;
    return true;
}

Polyhedron intersectHalfSpaces(const std::vector<FacetPlane>& planes, double scale) {
    const double feasibleTol = 1e-9 * scale, mergeTol = 1e-9 * scale, onTol = 1e-8 * scale;
    const size_t n = planes.size();
    Polyhedron poly;
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j)
            for (size_t k = j + 1; k < n; ++k) {
                Vec3d p;
                if (!intersect3(planes[i], planes[j], planes[k], p)) continue;
                bool inside = true;
                for (size_t m = 0; m < n && inside; ++m)
                    inside = dot(planes[m].n, p) <= planes[m].d + feasibleTol;
                if (!inside) continue;
                bool merged = false;
                for (const Vec3d& v : poly.vertices)
                    if (lengthSquared(v - p) <= mergeTol * mergeTol) {
                        merged = true;
                        break;
                    }
                if (!merged) poly.vertices.push_back(p);
            }
    poly.faces.resize(n);
    for (size_t f = 0; f < n; ++f) {
        const FacetPlane& pl = planes[f];
        std::vector<uint32_t> ids;
        Vec3d centre{0, 0, 0};
        for (uint32_t v = 0; v < poly.vertices.size(); ++v)
            if (std::abs(dot(pl.n, poly.vertices[v]) - pl.d) <= onTol) {
                ids.push_back(v);
                centre += poly.vertices[v];
            }
        if (ids.size() < 3) continue;
        centre /= double(ids.size());
        // Counter-clockwise about the outward normal: u × v = n.
        Vec3d u = std::abs(pl.n.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
        u = normalize(cross(u, pl.n));
        Vec3d w = cross(pl.n, u);
        std::vector<double> angle(poly.vertices.size());
        for (uint32_t v : ids) {
            Vec3d r = poly.vertices[v] - centre;
            angle[v] = std::atan2(dot(r, w), dot(r, u));
        }
        std::sort(ids.begin(), ids.end(),
                  [&](uint32_t a, uint32_t b) { return angle[a] < angle[b]; });
        double area2 = 0;
        for (size_t i = 1; i + 1 < ids.size(); ++i)
            area2 += dot(pl.n, cross(poly.vertices[ids[i]] - poly.vertices[ids[0]],
                                     poly.vertices[ids[i + 1]] - poly.vertices[ids[0]]));
        if (area2 <= 1e-12 * scale * scale) continue; // touches the solid in an edge or a point
        poly.faces[f] = std::move(ids);
    }
    return poly;
}

std::vector<std::string> checkDesign(const std::vector<FacetPlane>& planes, const Polyhedron& p) {
    std::vector<std::string> problems;
    std::map<std::string, std::pair<int, int>> bad; // kind -> (missing, misshapen)
    for (size_t f = 0; f < planes.size(); ++f) {
        if (p.faces[f].empty())
            ++bad[planes[f].kind].first;
        else if (planes[f].expectedVertices > 0 &&
                 int(p.faces[f].size()) != planes[f].expectedVertices)
            ++bad[planes[f].kind].second;
    }
    for (auto& [kind, counts] : bad) {
        std::ostringstream s;
        s << "the stone does not close as designed: ";
        if (counts.first) s << counts.first << " " << kind << " facet(s) vanish";
        if (counts.first && counts.second) s << " and ";
        if (counts.second)
            s << counts.second << " " << kind << " facet(s) are cut into another shape";
        s << " (facet planes cross each other; try a less extreme combination of proportions)";
        problems.push_back(s.str());
    }
    return problems;
}

void refineHorizontalEdges(Polyhedron& p, double maxLength, double scale) {
    std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> split; // low id -> high id
    for (auto& face : p.faces) {
        if (face.empty()) continue;
        std::vector<uint32_t> out;
        for (size_t i = 0; i < face.size(); ++i) {
            uint32_t a = face[i], b = face[(i + 1) % face.size()];
            out.push_back(a);
            const Vec3d &pa = p.vertices[a], &pb = p.vertices[b];
            double len = length(pb - pa);
            if (std::abs(pa.y - pb.y) > 1e-9 * scale || len <= maxLength) continue;
            uint32_t lo = std::min(a, b), hi = std::max(a, b);
            auto it = split.find({lo, hi});
            if (it == split.end()) {
                int pieces = int(std::ceil(len / maxLength));
                std::vector<uint32_t> ids;
                Vec3d from = p.vertices[lo], to = p.vertices[hi];
                for (int k = 1; k < pieces; ++k) {
                    ids.push_back(uint32_t(p.vertices.size()));
                    p.vertices.push_back(from + (to - from) * (double(k) / pieces));
                }
                it = split.emplace(std::make_pair(lo, hi), std::move(ids)).first;
            }
            if (a == lo)
                out.insert(out.end(), it->second.begin(), it->second.end());
            else
                out.insert(out.end(), it->second.rbegin(), it->second.rend());
        }
        face = std::move(out);
    }
}

namespace {

double minAngle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    auto ang = [](const Vec3d& p, const Vec3d& q, const Vec3d& r) {
        Vec3d u = q - p, v = r - p;
        return std::atan2(length(cross(u, v)), dot(u, v));
    };
    return std::min({ang(a, b, c), ang(b, c, a), ang(c, a, b)});
}

// Triangles of one convex polygon (indices into `pos`) maximising the smallest angle: the
// classic interval dynamic programme, exact and cheap for facet-sized polygons, and it handles
// the collinear points that refined edges leave on the sides.
std::vector<std::array<uint32_t, 3>> triangulate(const std::vector<uint32_t>& poly,
                                                 const std::vector<Vec3d>& pos) {
    const size_t n = poly.size();
    if (n == 3) return {{poly[0], poly[1], poly[2]}};
    std::vector<double> best(n * n, 10.0); // best[i*n+j]: polygon i..j closed by chord j-i
    std::vector<int> pick(n * n, -1);
    for (size_t len = 2; len < n; ++len)
        for (size_t i = 0; i + len < n; ++i) {
            size_t j = i + len;
            double bq = -1;
            for (size_t k = i + 1; k < j; ++k) {
                double q = minAngle(pos[poly[i]], pos[poly[k]], pos[poly[j]]);
                if (k > i + 1) q = std::min(q, best[i * n + k]);
                if (j > k + 1) q = std::min(q, best[k * n + j]);
                if (q > bq) bq = q, pick[i * n + j] = int(k);
            }
            best[i * n + j] = bq;
        }
    std::vector<std::array<uint32_t, 3>> tris;
    std::vector<std::pair<size_t, size_t>> stack{{0, n - 1}};
    while (!stack.empty()) {
        auto [i, j] = stack.back();
        stack.pop_back();
        if (j < i + 2) continue;
        size_t k = size_t(pick[i * n + j]);
        tris.push_back({poly[i], poly[k], poly[j]});
        stack.push_back({i, k});
        stack.push_back({k, j});
    }
    return tris;
}

} // namespace

MeshData toMesh(const std::vector<FacetPlane>& planes, const Polyhedron& p) {
    MeshData mesh;
    mesh.positions.reserve(p.vertices.size());
    for (const Vec3d& v : p.vertices) mesh.positions.push_back(Vec3f(v));
    for (size_t f = 0; f < planes.size(); ++f) {
        if (p.faces[f].empty()) continue;
        uint32_t id = mesh.facetCount++;
        mesh.facetKinds.push_back(planes[f].kind);
        for (auto& t : triangulate(p.faces[f], p.vertices)) {
            mesh.triangles.push_back(t);
            mesh.facetIds.push_back(id);
        }
    }
    return mesh;
}

bool isClosedOutward(const MeshData& m) {
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    double volume6 = 0;
    for (auto& t : m.triangles) {
        for (int i = 0; i < 3; ++i) ++edges[{t[i], t[(i + 1) % 3]}];
        volume6 += dot(Vec3d(m.positions[t[0]]),
                       cross(Vec3d(m.positions[t[1]]), Vec3d(m.positions[t[2]])));
    }
    for (auto& [e, n] : edges) {
        auto rev = edges.find({e.second, e.first});
        if (n != 1 || rev == edges.end() || rev->second != 1) return false;
    }
    return volume6 > 0;
}

} // namespace gpm::gems
