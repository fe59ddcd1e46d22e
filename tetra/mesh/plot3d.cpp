// PLOT3D whole-grid single-zone 3D XYZ + Q files (NASA PLOT3D User's Manual, "Data file
// formats": whole, 3D, single or multiple grid with one grid) and raw volumes.
//
// Layout detection, per file, tries both byte orders and takes the first that fits:
//  * Fortran unformatted (record markers: int32 length before and after each record),
//    recognised by a leading marker of 12 (ni nj nk) or 4 (ngrid = 1); the payload
//    record's length then fixes the precision (float32/64) and whether IBLANK is present;
//  * plain binary ("C" style) with an optional leading ngrid = 1; precision and IBLANK are
//    the smallest of {12n, 16n, 24n, 28n} payload bytes (n points) after which only zero
//    bytes follow (trailing padding is ignored: Blunt Fin's Q file has 484).
// IBLANK: cells with any blanked corner (IBLANK = 0) are dropped and counted as skipped.
// Q: fsmach, alpha, re, time, then Q[5][n] (density, x/y/z momentum, stagnation energy).
#include <fmt/format.h>

#include <cmath>

#include "core/limits.h"
#include "tetra/mesh/io_detail.h"
#include "tetra/mesh/points.h"
#include "tetra/mesh/structured.h"

namespace tetrast::tetra {

namespace {

using detail::load;

struct Layout {
    bool big = true;
    bool records = false;
    size_t payload = 0;  // offset of the data after the header (at its record marker)
    GridDims dims;
};

bool plausible(int64_t a, int64_t b, int64_t c) {
    int64_t ab = 0, abc = 0;
    return a >= 1 && b >= 1 && c >= 1 && a <= (1 << 24) && b <= (1 << 24) && c <= (1 << 24) &&
           !__builtin_mul_overflow(a, b, &ab) && !__builtin_mul_overflow(ab, c, &abc) &&
           abc <= int64_t{kNoTet};
}

bool allZero(const std::string& bytes, size_t from) {
    for (size_t i = from; i < bytes.size(); ++i)
        if (bytes[i] != 0) return false;
    return true;
}

// Header candidates in order of preference for one byte order.
std::vector<Layout> headerCandidates(const std::string& b, bool big, const std::string& file) {
    std::vector<Layout> out;
    auto i32 = [&](size_t off) -> int64_t {
        return off + 4 <= b.size() ? load<int32_t>(b.data() + off, big) : INT64_MIN;
    };
    auto add = [&](bool records, size_t dimsAt, size_t payload) {
        const int64_t a = i32(dimsAt), c = i32(dimsAt + 4), d = i32(dimsAt + 8);
        if (!plausible(a, c, d)) return;
        out.push_back(
            {big,
             records,
             payload,
             {static_cast<uint32_t>(a), static_cast<uint32_t>(c), static_cast<uint32_t>(d)}});
    };
    if (i32(0) == 12 && i32(16) == 12) add(true, 4, 20);
    if (i32(0) == 4 && i32(8) == 4 && i32(12) == 12 && i32(28) == 12) {
        if (i32(4) != 1)
            TETRAST_UNSUPPORTED_AT(FileLoc(file),
                                   fmt::format("multi-grid PLOT3D with {} grids", i32(4)));
        add(true, 16, 32);
    }
    if (i32(0) == 1) add(false, 4, 16);
    add(false, 0, 12);
    return out;
}

struct Payload {
    size_t realSize = 4;
    bool iblank = false;
};

// Fortran records: reads the marker at `off`, checks its trailing twin, returns its length.
bool record(const std::string& b, size_t off, bool big, size_t& len) {
    if (off + 4 > b.size()) return false;
    const int64_t l = load<int32_t>(b.data() + off, big);
    if (l < 0 || off + 8 + static_cast<size_t>(l) > b.size()) return false;
    if (load<int32_t>(b.data() + off + 4 + static_cast<size_t>(l), big) != l) return false;
    len = static_cast<size_t>(l);
    return true;
}

double real(const char* p, size_t size, bool big) {
    return size == 4 ? static_cast<double>(load<float>(p, big)) : load<double>(p, big);
}

struct Grid {
    Layout layout;
    Payload payload;
    size_t dataAt = 0;  // first coordinate byte
};

Grid detectXyz(const std::string& b, const std::string& file) {
    const size_t size = b.size();
    for (bool big : {true, false})
        for (const Layout& l : headerCandidates(b, big, file)) {
            const size_t n = l.dims.pointCount();
            if (l.records) {
                size_t len;
                if (!record(b, l.payload, big, len)) continue;
                for (size_t s : {size_t{4}, size_t{8}})
                    for (bool ib : {false, true})
                        if (len == 3 * n * s + (ib ? 4 * n : 0)) return {l, {s, ib}, l.payload + 4};
                continue;
            }
            // The smallest layout whose remainder is zero padding. A larger layout would
            // have to read real data as all zeros (every IBLANK 0 = everything blanked, or
            // the second half of a float64 grid 0 = a flat grid), so smallest is right.
            const size_t left = size - l.payload;
            Payload best{0, false};
            size_t bestNeed = 0;
            for (size_t s : {size_t{4}, size_t{8}})
                for (bool ib : {false, true}) {
                    const size_t need = 3 * n * s + (ib ? 4 * n : 0);
                    if (!bestNeed && need <= left && allZero(b, l.payload + need)) {
                        bestNeed = need;
                        best = {s, ib};
                    }
                }
            if (bestNeed) return {l, best, l.payload};
        }
    std::string dims = "unreadable";
    if (size >= 12)
        dims = fmt::format("{} x {} x {} if big-endian", load<int32_t>(b.data(), true),
                           load<int32_t>(b.data() + 4, true), load<int32_t>(b.data() + 8, true));
    throw InputError(FileLoc(file),
                     fmt::format("not a whole-grid single-zone 3D PLOT3D XYZ file: header reads "
                                 "{}, and no layout (float32/float64, with or without IBLANK, "
                                 "with or without Fortran record markers) fits the file's {} "
                                 "bytes",
                                 dims, size));
}

double qFunction(const std::string& fn, const double q[5], bool& known) {
    known = true;
    constexpr double kGamma = 1.4;
    const double rho = q[0];
    const double m2 = q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    if (fn == "density") return rho;
    if (fn == "x_momentum") return q[1];
    if (fn == "y_momentum") return q[2];
    if (fn == "z_momentum") return q[3];
    if (fn == "energy") return q[4];
    if (fn == "velocity_magnitude") return std::sqrt(m2) / rho;
    const double p = (kGamma - 1.0) * (q[4] - 0.5 * m2 / rho);
    if (fn == "pressure") return p;
    if (fn == "mach") return (std::sqrt(m2) / rho) / std::sqrt(kGamma * p / rho);
    known = false;
    return 0.0;
}

// The PLOT3D function to compute: `function`, else opt.field, else density; an error naming
// `file` if it is not one of qFunction's names.
std::string resolveFunction(const std::string& function, const LoadOptions& opt,
                            const std::string& file) {
    std::string fn = function.empty() ? opt.field : function;
    if (fn.empty()) fn = "density";
    bool known;
    const double dummy[5] = {1, 0, 0, 0, 1};
    qFunction(fn, dummy, known);
    if (!known)
        throw InputError(FileLoc(file), fmt::format("unknown PLOT3D function '{}', expected "
                                                    "density, x_momentum, y_momentum, "
                                                    "z_momentum, energy, velocity_magnitude, "
                                                    "pressure or mach",
                                                    fn));
    return fn;
}

// The grid points of the XYZ file (x, y, z blocks) into `mesh`; with IBLANK, which points
// are blanked (IBLANK 0) into `blanked`.
void readXyzPoints(const std::string& b, const Grid& g, TetMesh& mesh, std::vector<bool>& blanked) {
    const size_t n = g.layout.dims.pointCount(), s = g.payload.realSize;
    mesh.x.resize(n);
    mesh.y.resize(n);
    mesh.z.resize(n);
    const char* p = b.data() + g.dataAt;
    const bool big = g.layout.big;
    for (size_t i = 0; i < n; ++i) {
        mesh.x[i] = real(p + i * s, s, big);
        mesh.y[i] = real(p + (n + i) * s, s, big);
        mesh.z[i] = real(p + (2 * n + i) * s, s, big);
    }
    if (g.payload.iblank) {
        const char* ib = p + 3 * n * s;
        blanked.resize(n);
        for (size_t i = 0; i < n; ++i) blanked[i] = load<int32_t>(ib + 4 * i, big) == 0;
    }
}

// Where the Q array of a candidate header layout starts (`at`) and its real size (`qs`);
// false if the layout does not fit the file.
bool qPayload(const std::string& qb, const Layout& l, size_t n, size_t& qs, size_t& at) {
    if (l.records) {
        size_t hl, ql;
        if (!record(qb, l.payload, l.big, hl) || (hl != 16 && hl != 32)) return false;
        qs = hl / 4;
        const size_t qat = l.payload + 8 + hl;
        if (!record(qb, qat, l.big, ql) || ql != 5 * n * qs) return false;
        at = qat + 4;
        return true;
    }
    for (size_t cs : {size_t{4}, size_t{8}}) {  // smallest first, as for XYZ
        const size_t need = 4 * cs + 5 * n * cs;
        if (need <= qb.size() - l.payload && allZero(qb, l.payload + need)) {
            qs = cs;
            at = l.payload + 4 * qs;
            return true;
        }
    }
    return false;
}

// The function `fn` of the Q file's Q[5][n] (reals of size qs at byte `at`) per point.
std::vector<double> qValues(const std::string& qb, const std::string& qName, size_t n, size_t qs,
                            size_t at, bool big, const std::string& fn) {
    const char* qp = qb.data() + at;
    std::vector<double> v(n);
    for (size_t i = 0; i < n; ++i) {
        double qv[5];
        for (size_t k = 0; k < 5; ++k) {
            qv[k] = real(qp + (k * n + i) * qs, qs, big);
            if (!std::isfinite(qv[k]))
                throw InputError(
                    FileLoc::elem(qName, "offset", static_cast<int64_t>(at + (k * n + i) * qs)),
                    fmt::format("Q{} of point {} is {}, expected a finite number", k, i, qv[k]));
        }
        bool known;
        v[i] = qFunction(fn, qv, known);
    }
    return v;
}

// Reads the Q file for the grid `d` of `xyzName` (tried in the XYZ file's byte order first)
// and sets `fn` as the mesh's field.
void readQField(const std::filesystem::path& q, const GridDims& d, bool xyzBig,
                const std::filesystem::path& xyz, const std::string& fn, TetMesh& mesh) {
    const std::string qb = detail::readFileBytes(q);
    const std::string qName = q.string();
    const size_t n = d.pointCount();
    for (bool qbig : {xyzBig, !xyzBig})
        for (const Layout& l : headerCandidates(qb, qbig, qName)) {
            if (l.dims.ni != d.ni || l.dims.nj != d.nj || l.dims.nk != d.nk) continue;
            size_t qs = 0, at = 0;
            if (!qPayload(qb, l, n, qs, at)) continue;
            mesh.setField(fn, qValues(qb, qName, n, qs, at, qbig, fn));
            return;
        }
    std::string hdr = "unreadable";
    if (qb.size() >= 12)
        hdr =
            fmt::format("{} x {} x {}", load<int32_t>(qb.data(), xyzBig),
                        load<int32_t>(qb.data() + 4, xyzBig), load<int32_t>(qb.data() + 8, xyzBig));
    throw InputError(FileLoc(qName),
                     fmt::format("not a PLOT3D Q file for the {} x {} x {} grid of {}: "
                                 "header reads {}; expected the grid dimensions, 4 "
                                 "reals (fsmach, alpha, re, time) and 5 x {} reals "
                                 "({} bytes as float32), file has {} bytes",
                                 d.ni, d.nj, d.nk, xyz.filename().string(), hdr, n,
                                 12 + 16 + 20 * n, qb.size()));
}

// Drops the tets of every cell with a blanked corner (counted in cellsSkipped).
// appendStructuredTets emits `split` tets per cell, cells in i-fastest order.
void dropBlankedCells(TetMesh& mesh, const GridDims& d, const std::vector<bool>& blanked, int split,
                      LoadReport& rep) {
    const auto per = static_cast<size_t>(split);
    TETRAST_CHECK_EQ(mesh.tetCount(), d.cellCount() * per);
    size_t kept = 0, cell = 0;
    for (uint32_t k = 0; k + 1 < d.nk; ++k)
        for (uint32_t j = 0; j + 1 < d.nj; ++j)
            for (uint32_t i = 0; i + 1 < d.ni; ++i, ++cell) {
                bool blank = false;
                for (uint32_t c = 0; c < 8; ++c)
                    blank = blank ||
                            blanked[(i + (c & 1)) + size_t{d.ni} * ((j + ((c >> 1) & 1)) +
                                                                    size_t{d.nj} * (k + (c >> 2)))];
                if (blank) {
                    ++rep.cellsSkipped;
                    continue;
                }
                for (size_t t = 0; t < per; ++t) mesh.tets[kept++] = mesh.tets[cell * per + t];
            }
    mesh.tets.resize(kept);
}

}  // namespace

TetMesh readPlot3d(const std::filesystem::path& xyz, const std::filesystem::path& q,
                   const std::string& function, const LoadOptions& opt, LoadReport* report) {
    LoadReport local;
    LoadReport& rep = report ? *report : local;
    rep = {};
    const std::string xyzName = xyz.string();
    detail::checkSplit(opt.split, xyzName);
    const std::string fn = resolveFunction(function, opt, q.empty() ? xyzName : q.string());

    const std::string b = detail::readFileBytes(xyz);
    const Grid g = detectXyz(b, xyzName);
    const GridDims d = g.layout.dims;
    if (d.ni < 2 || d.nj < 2 || d.nk < 2)
        throw InputError(FileLoc(xyzName), fmt::format("grid {} x {} x {}: a volume needs at "
                                                       "least 2 points per axis",
                                                       d.ni, d.nj, d.nk));
    requireGridMemory(d.ni, d.nj, d.nk, opt.split, 1, FileLoc(xyzName));
    TetMesh mesh;
    std::vector<bool> blanked;
    readXyzPoints(b, g, mesh, blanked);
    if (!q.empty()) readQField(q, d, g.layout.big, xyz, fn, mesh);
    appendStructuredTets(mesh, d, opt.split);
    if (!blanked.empty()) dropBlankedCells(mesh, d, blanked, opt.split, rep);
    rep.tetsRead = mesh.tetCount();
    if (opt.validate) validateMesh(mesh, opt, rep, xyzName);
    return mesh;
}

RawType parseRawType(const std::string& name) {
    struct Entry {
        const char* name;
        RawType type;
    };
    static const Entry kNames[] = {
        {"uint8", RawType::Uint8},
        {"u8", RawType::Uint8},
        {"unsigned_char", RawType::Uint8},
        {"int8", RawType::Int8},
        {"i8", RawType::Int8},
        {"char", RawType::Int8},
        {"uint16", RawType::Uint16},
        {"u16", RawType::Uint16},
        {"int16", RawType::Int16},
        {"i16", RawType::Int16},
        {"uint32", RawType::Uint32},
        {"u32", RawType::Uint32},
        {"int32", RawType::Int32},
        {"i32", RawType::Int32},
        {"float32", RawType::Float32},
        {"float", RawType::Float32},
        {"f32", RawType::Float32},
        {"float64", RawType::Float64},
        {"double", RawType::Float64},
        {"f64", RawType::Float64},
    };
    for (const auto& e : kNames)
        if (detail::iequals(name, e.name)) return e.type;
    throw InputError(
        fmt::format("unknown raw volume type '{}', expected uint8, int8, uint16, "
                    "int16, uint32, int32, float32 or float64",
                    name));
}

TetMesh readRaw(const std::filesystem::path& file, const RawVolume& vol, const LoadOptions& opt,
                LoadReport* report) {
    LoadReport local;
    LoadReport& rep = report ? *report : local;
    rep = {};
    const std::string name = file.string();
    const auto [ni, nj, nk] = vol.dims;
    if (ni < 2 || nj < 2 || nk < 2)
        throw InputError(FileLoc(name), fmt::format("raw volume dims {} x {} x {}: a volume needs "
                                                    "at least 2 points per axis",
                                                    ni, nj, nk));
    const GridDims d{ni, nj, nk};
    detail::checkSplit(opt.split, name);
    if (checkedProduct({ni, nj, nk}, FileLoc(name), "raw volume dims") > size_t{kNoTet})
        throw InputError(FileLoc(name), "raw volume dims exceed the 32-bit index range");
    requireGridMemory(ni, nj, nk, opt.split, 1, FileLoc(name));
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(vol.spacing[static_cast<size_t>(a)]) ||
            vol.spacing[static_cast<size_t>(a)] == 0.0 ||
            !std::isfinite(vol.origin[static_cast<size_t>(a)]))
            throw InputError(FileLoc(name),
                             fmt::format("raw volume spacing ({}, {}, {}) / origin ({}, {}, {}): "
                                         "expected finite values and nonzero spacing",
                                         vol.spacing[0], vol.spacing[1], vol.spacing[2],
                                         vol.origin[0], vol.origin[1], vol.origin[2]));
    static const char* kTypeName[] = {"uint8",  "int8",  "uint16",  "int16",
                                      "uint32", "int32", "float32", "float64"};
    static const size_t kSize[] = {1, 1, 2, 2, 4, 4, 4, 8};
    const auto ti = static_cast<size_t>(vol.type);
    const size_t n = d.pointCount(), s = kSize[ti];
    const std::string b = detail::readFileBytes(file);
    if (b.size() != n * s)
        throw InputError(FileLoc(name), fmt::format("expected {} bytes ({} x {} x {} {}), file has "
                                                    "{}",
                                                    n * s, ni, nj, nk, kTypeName[ti], b.size()));
    TetMesh mesh;
    setRectilinearPoints(mesh, uniformAxis(vol.origin[0], vol.spacing[0], ni),
                         uniformAxis(vol.origin[1], vol.spacing[1], nj),
                         uniformAxis(vol.origin[2], vol.spacing[2], nk));
    std::vector<double> v(n);
    const bool big = vol.bigEndian;
    for (size_t p = 0; p < n; ++p) {
        const char* q = b.data() + p * s;
        switch (vol.type) {
            case RawType::Uint8:
                v[p] = static_cast<unsigned char>(*q);
                break;
            case RawType::Int8:
                v[p] = static_cast<signed char>(*q);
                break;
            case RawType::Uint16:
                v[p] = load<uint16_t>(q, big);
                break;
            case RawType::Int16:
                v[p] = load<int16_t>(q, big);
                break;
            case RawType::Uint32:
                v[p] = load<uint32_t>(q, big);
                break;
            case RawType::Int32:
                v[p] = load<int32_t>(q, big);
                break;
            case RawType::Float32:
                v[p] = static_cast<double>(load<float>(q, big));
                break;
            case RawType::Float64:
                v[p] = load<double>(q, big);
                break;
        }
    }
    mesh.setField("scalars", std::move(v));
    appendStructuredTets(mesh, d, opt.split);
    rep.tetsRead = mesh.tetCount();
    if (opt.validate) validateMesh(mesh, opt, rep, name);
    return mesh;
}

}  // namespace tetrast::tetra
