// Load-time mesh validation (tetra/mesh/mesh_io.h validateMesh): every problem is either
// an error or a counted repair, and `strict` turns each repair into an error.
//
// Order: sizes → finite coordinates and scalars → index range → duplicate-point merge →
// zero-volume removal and inversion repair → faces shared by more than two tets.
//
// Tolerances (documented in tetra/mesh/mesh_io.h):
//  * duplicates: points closer than mergeTolerance × (bounding-box diagonal) are merged into
//    the lowest-numbered one (found with a hash grid, O(n)); vertex order is kept, merged
//    points stay as unused vertices and keep their scalars; the tets are renumbered.
//  * zero volume: a tet is degenerate when it repeats a vertex or |6V| ≤ volumeTolerance ·
//    Lmax³ (Lmax its longest edge). 6V/Lmax³ is scale-free: 0.707 for a regular tet.
#include "tetra/mesh/validate.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numeric>
#include <span>
#include <unordered_map>

#include "core/error.h"
#include "tetra/mesh/mesh_io.h"

namespace tetrast::tetra {

namespace {

// Signed 6V and the squared longest edge of tet v (0, 0 if a vertex repeats).
void tetMeasure(const TetMesh& mesh, const Tet& v, double& six, double& lmax2) {
    six = 0.0;
    lmax2 = 0.0;
    for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b)
            if (v[static_cast<size_t>(a)] == v[static_cast<size_t>(b)]) return;
    const glm::dvec3 p[4] = {mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]),
                             mesh.position(v[3])};
    six = glm::dot(p[1] - p[0], glm::cross(p[2] - p[0], p[3] - p[0]));
    for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) {
            const glm::dvec3 e = p[b] - p[a];
            lmax2 = std::max(lmax2, glm::dot(e, e));
        }
}

}  // namespace

double relativeVolume(const TetMesh& mesh, size_t t) {
    double six, lmax2;
    tetMeasure(mesh, mesh.tets[t], six, lmax2);
    return lmax2 > 0 ? std::abs(six) / (lmax2 * std::sqrt(lmax2)) : 0.0;
}

std::vector<uint32_t> duplicatePointMap(const TetMesh& m, double tol) {
    const size_t n = m.vertexCount();
    std::vector<uint32_t> rep(n);
    std::iota(rep.begin(), rep.end(), 0u);
    if (n < 2) return rep;
    const Bounds3 bb = m.bounds();
    // Cells 64× the tolerance: a tolerance ball overlaps one cell per axis almost always,
    // and still holds few points for any sane tolerance. tol = 0 merges exact copies only.
    const double diag = std::max(glm::length(bb.extent()), 1e-300);
    const double cell = tol > 0 ? std::max(tol * 64.0, diag * 1e-15) : diag * 1e-15;
    const double tol2 = tol * tol;
    struct Key {
        int64_t i, j, k;
        bool operator==(const Key&) const = default;
    };
    struct KeyHash {
        size_t operator()(const Key& k) const {
            uint64_t h = static_cast<uint64_t>(k.i) * 0x9E3779B97F4A7C15ull;
            h ^= static_cast<uint64_t>(k.j) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
            h ^= static_cast<uint64_t>(k.k) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
            return static_cast<size_t>(h);
        }
    };
    std::unordered_map<Key, uint32_t, KeyHash> head;  // cell → first representative in it
    head.reserve(n);
    std::vector<uint32_t> next(n, kNoTet);  // chain of representatives within a cell
    auto cellOf = [&](double v, double lo) {
        return static_cast<int64_t>(std::floor((v - lo) / cell));
    };
    for (uint32_t p = 0; p < n; ++p) {
        const glm::dvec3 q = m.position(p);
        int64_t lo[3], hi[3];
        const double c[3] = {q.x, q.y, q.z}, l[3] = {bb.lo.x, bb.lo.y, bb.lo.z};
        for (int a = 0; a < 3; ++a) {
            lo[a] = cellOf(c[a] - tol, l[a]);
            hi[a] = cellOf(c[a] + tol, l[a]);
        }
        uint32_t best = kNoTet;
        for (int64_t i = lo[0]; i <= hi[0]; ++i)
            for (int64_t j = lo[1]; j <= hi[1]; ++j)
                for (int64_t k = lo[2]; k <= hi[2]; ++k) {
                    auto it = head.find({i, j, k});
                    if (it == head.end()) continue;
                    for (uint32_t r = it->second; r != kNoTet; r = next[r]) {
                        const glm::dvec3 d = m.position(r) - q;
                        if (glm::dot(d, d) <= tol2 && r < best) best = r;
                    }
                }
        if (best != kNoTet) {
            rep[p] = best;
            continue;
        }
        const Key own{cellOf(q.x, bb.lo.x), cellOf(q.y, bb.lo.y), cellOf(q.z, bb.lo.z)};
        auto [it, fresh] = head.try_emplace(own, p);
        if (!fresh) {
            // Append at the chain's end so chains stay in index order.
            uint32_t r = it->second;
            while (next[r] != kNoTet) r = next[r];
            next[r] = p;
        }
    }
    return rep;
}

namespace {

// True if `s` is well-formed UTF-8 (no overlong forms, surrogates or values past U+10FFFF).
bool validUtf8(std::string_view s) {
    size_t i = 0;
    while (i < s.size()) {
        const auto c = static_cast<unsigned char>(s[i]);
        const size_t n = c < 0x80         ? 1
                         : (c >> 5) == 6  ? 2
                         : (c >> 4) == 14 ? 3
                         : (c >> 3) == 30 ? 4
                                          : 0;
        if (n == 0 || i + n > s.size()) return false;
        uint32_t cp = n == 1 ? c : c & (0x7fu >> n);
        for (size_t k = 1; k < n; ++k) {
            const auto d = static_cast<unsigned char>(s[i + k]);
            if ((d >> 6) != 2) return false;
            cp = (cp << 6) | (d & 0x3fu);
        }
        const uint32_t minCp[5] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < minCp[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
        i += n;
    }
    return true;
}

// Field names reach JSON output and messages: they must be UTF-8 text.
void checkFieldNames(const TetMesh& mesh, const std::string& file) {
    for (size_t f = 0; f < mesh.fields.size(); ++f) {
        const std::string& name = mesh.fields[f].name;
        if (validUtf8(name)) continue;
        std::string shown;
        for (const char ch : name) {
            const auto u = static_cast<unsigned char>(ch);
            shown += u >= 0x20 && u < 0x7f ? std::string(1, ch) : fmt::format("\\x{:02x}", u);
        }
        throw InputError(FileLoc(file), fmt::format("field {} has the name \"{}\", which is not "
                                                    "valid UTF-8; expected a UTF-8 name",
                                                    f, shown));
    }
}

// The renderers work in binary32: coordinates must stay inside its normal range and the
// mesh must be wide enough that its tets do not all round to points.
void checkScale(const TetMesh& mesh, const std::string& file) {
    constexpr double kMaxCoordinate = 1e30, kMinExtent = 1e-30;
    for (size_t i = 0; i < mesh.vertexCount(); ++i)
        if (std::abs(mesh.x[i]) > kMaxCoordinate || std::abs(mesh.y[i]) > kMaxCoordinate ||
            std::abs(mesh.z[i]) > kMaxCoordinate)
            throw InputError(FileLoc::elem(file, "point", static_cast<int64_t>(i)),
                             fmt::format("coordinates ({}, {}, {}) are beyond +-{:g}, expected "
                                         "coordinates the binary32 renderers can represent "
                                         "(scale the mesh)",
                                         mesh.x[i], mesh.y[i], mesh.z[i], kMaxCoordinate));
    const glm::dvec3 e = mesh.bounds().extent();
    const double extent = std::max({e.x, e.y, e.z});
    if (mesh.vertexCount() > 0 && extent < kMinExtent)
        throw InputError(FileLoc(file),
                         fmt::format("the mesh is {:g} wide, expected at least {:g} (binary32 "
                                     "rendering cannot resolve smaller cells; scale the mesh)",
                                     extent, kMinExtent));
}

// The tets (in index order) that use the face with sorted vertices `face`.
std::vector<size_t> faceUsers(const TetMesh& m, const std::array<uint32_t, 3>& face) {
    std::vector<size_t> users;
    for (size_t t = 0; t < m.tetCount(); ++t)
        for (const auto& lf : kTetFace) {
            std::array<uint32_t, 3> s = {m.tets[t][static_cast<size_t>(lf[0])],
                                         m.tets[t][static_cast<size_t>(lf[1])],
                                         m.tets[t][static_cast<size_t>(lf[2])]};
            std::sort(s.begin(), s.end());
            if (s == face) users.push_back(t);
        }
    return users;
}

// Two positively oriented tets that share a face use it with the same winding: they lie on
// the same side of it, so they overlap (a duplicated tet, or a cell folded over its
// neighbour, e.g. a pyramid whose apex lies inside the next cell).
[[noreturn]] void failSameSide(const TetMesh& m, const std::array<uint32_t, 3>& face,
                               const std::string& file) {
    const std::vector<size_t> users = faceUsers(m, face);
    TETRAST_CHECK_EQ(users.size(), size_t{2});
    Tet a = m.tets[users[0]], b = m.tets[users[1]];
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    if (a == b)
        throw InputError(FileLoc::elem(file, "tet", static_cast<int64_t>(users[1])),
                         fmt::format("duplicates tet {} (the same four vertices {}, {}, {}, {}); "
                                     "expected each tet once",
                                     users[0], a[0], a[1], a[2], a[3]));
    throw InputError(FileLoc::elem(file, "tet", static_cast<int64_t>(users[1])),
                     fmt::format("lies on the same side of face ({}, {}, {}) as tet {}: the "
                                 "cells overlap or fold over each other; expected the two cells "
                                 "sharing a face on opposite sides of it",
                                 face[0], face[1], face[2], users[0]));
}

[[noreturn]] void failSharedByMore(const TetMesh& m, const std::array<uint32_t, 3>& face,
                                   const std::string& file) {
    const std::vector<size_t> users = faceUsers(m, face);
    std::string list;
    for (size_t u : users) list += (list.empty() ? "" : ", ") + std::to_string(u);
    throw InputError(FileLoc::elem(file, "tet", static_cast<int64_t>(users.back())),
                     fmt::format("face ({}, {}, {}) is shared by {} tets ({}); a conforming mesh "
                                 "shares a face by at most two",
                                 face[0], face[1], face[2], users.size(), list));
}

// Throws if a face is shared by more than two tets, or by two on the same side of it (which
// for positively oriented tets means the same winding). Faces are bucketed by their
// smallest vertex and winding (counting sort) and each bucket sorted by the other two
// vertices: O(n) plus tiny sorts.
void checkFaceSharing(const TetMesh& m, const std::string& file) {
    const size_t nv = m.vertexCount(), nt = m.tetCount();
    std::vector<uint32_t> start(2 * nv + 1, 0);
    // Sorted vertices and the bucket 2 * smallest + (odd permutation of the sorted order).
    auto sorted = [&](const Tet& t, int f, size_t& bucket) {
        const auto& lf = kTetFace[static_cast<size_t>(f)];
        uint32_t a = t[static_cast<size_t>(lf[0])], b = t[static_cast<size_t>(lf[1])],
                 c = t[static_cast<size_t>(lf[2])];
        const bool even = int{a < b} + int{b < c} + int{c < a} == 2;
        if (a > b) std::swap(a, b);
        if (b > c) std::swap(b, c);
        if (a > b) std::swap(a, b);
        bucket = 2 * size_t{a} + (even ? 0 : 1);
        return std::array<uint32_t, 3>{a, b, c};
    };
    size_t bucket = 0;
    for (const Tet& t : m.tets)
        for (int f = 0; f < 4; ++f) {
            sorted(t, f, bucket);
            ++start[bucket + 1];
        }
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<uint64_t> rest(nt * 4);
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (const Tet& t : m.tets)
        for (int f = 0; f < 4; ++f) {
            const auto s = sorted(t, f, bucket);
            rest[fill[bucket]++] = (static_cast<uint64_t>(s[1]) << 32) | s[2];
        }
    auto range = [&](size_t bk) {
        return std::span<uint64_t>(rest.data() + start[bk], start[bk + 1] - start[bk]);
    };
    for (size_t a = 0; a < nv; ++a) {
        const std::span<uint64_t> even = range(2 * a), odd = range(2 * a + 1);
        if (even.size() + odd.size() < 2) continue;
        std::sort(even.begin(), even.end());
        std::sort(odd.begin(), odd.end());
        auto faceOf = [&](uint64_t key) {
            return std::array<uint32_t, 3>{static_cast<uint32_t>(a),
                                           static_cast<uint32_t>(key >> 32),
                                           static_cast<uint32_t>(key & 0xffffffffu)};
        };
        for (int w = 0; w < 2; ++w) {
            const std::span<uint64_t> side = w ? odd : even, other = w ? even : odd;
            for (size_t i = 0; i < side.size();) {
                size_t j = i + 1;
                while (j < side.size() && side[j] == side[i]) ++j;
                const auto [lo, hi] = std::equal_range(other.begin(), other.end(), side[i]);
                const size_t users = (j - i) + static_cast<size_t>(hi - lo);
                if (users > 2) failSharedByMore(m, faceOf(side[i]), file);
                if (j - i == 2) failSameSide(m, faceOf(side[i]), file);
                i = j;
            }
        }
    }
}

}  // namespace

void validateMesh(TetMesh& mesh, const LoadOptions& opt, LoadReport& report,
                  const std::string& file) {
    const size_t nv = mesh.vertexCount();
    TETRAST_CHECK(mesh.y.size() == nv && mesh.z.size() == nv);
    for (const auto& f : mesh.fields) TETRAST_CHECK_EQ(f.values.size(), nv);
    if (nv > size_t{kNoTet})
        throw InputError(FileLoc(file), fmt::format("{} points exceed the 32-bit index range", nv));

    for (size_t i = 0; i < nv; ++i)
        if (!std::isfinite(mesh.x[i]) || !std::isfinite(mesh.y[i]) || !std::isfinite(mesh.z[i]))
            throw InputError(FileLoc::elem(file, "point", static_cast<int64_t>(i)),
                             fmt::format("coordinates ({}, {}, {}) are not finite, expected "
                                         "finite numbers",
                                         mesh.x[i], mesh.y[i], mesh.z[i]));
    checkScale(mesh, file);
    checkFieldNames(mesh, file);
    for (const auto& f : mesh.fields)
        for (size_t i = 0; i < nv; ++i)
            if (!std::isfinite(f.values[i]))
                throw InputError(FileLoc::elem(file, "point", static_cast<int64_t>(i)),
                                 fmt::format("scalar '{}' is {}, expected a finite number", f.name,
                                             f.values[i]));
    for (size_t t = 0; t < mesh.tetCount(); ++t)
        for (uint32_t v : mesh.tets[t])
            if (v >= nv)
                throw InputError(FileLoc::elem(file, "tet", static_cast<int64_t>(t)),
                                 fmt::format("vertex index {} is out of range, expected 0..{} "
                                             "(the mesh has {} points)",
                                             v, static_cast<int64_t>(nv) - 1, nv));

    // Duplicate points.
    if (opt.mergeTolerance >= 0 && nv > 1) {
        const double tol = opt.mergeTolerance * glm::length(mesh.bounds().extent());
        const std::vector<uint32_t> rep = duplicatePointMap(mesh, tol);
        size_t merged = 0;
        for (uint32_t i = 0; i < nv; ++i) {
            if (rep[i] == i) continue;
            if (opt.strict)
                throw InputError(
                    FileLoc::elem(file, "point", i),
                    fmt::format("duplicates point {} (distance {:.3g}, merge tolerance {:.3g}); "
                                "strict mode does not merge points",
                                rep[i], glm::length(mesh.position(i) - mesh.position(rep[i])),
                                tol));
            ++merged;
        }
        if (merged) {
            for (Tet& t : mesh.tets)
                for (uint32_t& v : t) v = rep[v];
        }
        report.duplicateVerticesMerged += merged;
    }

    // Zero-volume and inverted tets. Tet indices in messages are those before removal.
    size_t kept = 0;
    for (size_t t = 0; t < mesh.tetCount(); ++t) {
        Tet v = mesh.tets[t];
        double six, lmax2;
        tetMeasure(mesh, v, six, lmax2);
        const bool repeated = lmax2 == 0.0;
        const double limit = opt.volumeTolerance * lmax2 * std::sqrt(lmax2);
        if (repeated || std::abs(six) <= limit) {
            if (opt.strict)
                throw InputError(
                    FileLoc::elem(file, "tet", static_cast<int64_t>(t)),
                    fmt::format("has zero volume (vertices {}, {}, {}, {}; |6V| = {:.3g}, "
                                "tolerance {:.3g} = {:g} x longest edge^3)",
                                v[0], v[1], v[2], v[3], std::abs(six), limit, opt.volumeTolerance));
            ++report.degenerateTetsRemoved;
            continue;
        }
        if (six < 0) {
            if (opt.strict)
                throw InputError(FileLoc::elem(file, "tet", static_cast<int64_t>(t)),
                                 fmt::format("is inverted (vertices {}, {}, {}, {}; signed "
                                             "volume {:.6g}), expected positive orientation",
                                             v[0], v[1], v[2], v[3], six / 6.0));
            std::swap(v[2], v[3]);
            ++report.invertedTetsFixed;
        }
        mesh.tets[kept++] = v;
    }
    mesh.tets.resize(kept);
    if (mesh.tets.empty())
        throw InputError(
            FileLoc(file),
            fmt::format("no tetrahedra left ({} read, {} zero-volume removed, {} "
                        "non-volume cells skipped), expected a volume mesh",
                        report.tetsRead, report.degenerateTetsRemoved, report.cellsSkipped));

    checkFaceSharing(mesh, file);
}

}  // namespace tetrast::tetra
