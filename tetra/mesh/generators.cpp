// Generators: structured grids with analytic fields, built-in closed surfaces (torus,
// hollow sphere, helical gear, two interleaved gears) and their TetGen tetrahedralization.
#include "tetra/mesh/generators.h"

#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tetgen.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <map>
#include <numbers>
#include <unordered_map>

#include "core/error.h"
#include "core/limits.h"
#include "tetra/mesh/points.h"
#include "tetra/mesh/structured.h"

namespace tetrast::tetra {

namespace {

constexpr double kPi = std::numbers::pi;

void addTri(SurfaceMesh& s, uint32_t a, uint32_t b, uint32_t c) { s.faces.push_back({a, b, c}); }

uint32_t addPoint(SurfaceMesh& s, const glm::dvec3& p) {
    s.points.push_back(p);
    return static_cast<uint32_t>(s.points.size() - 1);
}

// An icosphere of `level` subdivisions appended to s; `inward` flips the faces.
void appendIcosphere(SurfaceMesh& s, double radius, int level, bool inward) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    const uint32_t base = static_cast<uint32_t>(s.points.size());
    std::vector<glm::dvec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                 {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                 {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<uint32_t, 3>> f = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (auto& p : v) p = glm::normalize(p);
    for (int l = 0; l < level; ++l) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            const auto key = std::minmax(a, b);
            auto [it, fresh] = mid.try_emplace({key.first, key.second}, 0u);
            if (fresh) {
                v.push_back(glm::normalize(v[a] + v[b]));
                it->second = static_cast<uint32_t>(v.size() - 1);
            }
            return it->second;
        };
        std::vector<std::array<uint32_t, 3>> g;
        g.reserve(f.size() * 4);
        for (const auto& tri : f) {
            const uint32_t ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]),
                           ca = midpoint(tri[2], tri[0]);
            g.push_back({tri[0], ab, ca});
            g.push_back({tri[1], bc, ab});
            g.push_back({tri[2], ca, bc});
            g.push_back({ab, bc, ca});
        }
        f = std::move(g);
    }
    for (const auto& p : v) s.points.push_back(p * radius);
    for (const auto& tri : f) {
        if (inward)
            addTri(s, base + tri[0], base + tri[2], base + tri[1]);
        else
            addTri(s, base + tri[0], base + tri[1], base + tri[2]);
    }
}

// The gear profile in the xy plane, counter-clockwise: per tooth (pitch P, starting at
// angle kP) root → rising flank → tip → falling flank → root arc midpoint. The tooth spans
// [0, 0.5P] at the root and [0.15P, 0.35P] at the tip, so the profile is star-shaped
// about the centre (the caps are fans from the axis).
std::vector<glm::dvec2> gearProfile(const GearParams& g) {
    const double pitch = 2.0 * kPi / g.teeth;
    std::vector<glm::dvec2> out;
    const double frac[5] = {0.0, 0.15, 0.35, 0.5, 0.75};
    const double rad[5] = {g.rootRadius, g.outerRadius, g.outerRadius, g.rootRadius, g.rootRadius};
    for (int k = 0; k < g.teeth; ++k)
        for (int p = 0; p < 5; ++p) {
            const double a = pitch * (k + frac[p]);
            out.push_back({rad[p] * std::cos(a), rad[p] * std::sin(a)});
        }
    return out;
}

// Appends an extruded, linearly twisted gear: layer l at z = thickness·(l/L − ½) is the
// profile rotated by base + hand·twist·(l/L − ½), moved by `offset`.
void appendGear(SurfaceMesh& s, const GearParams& g, double baseRad, double hand,
                const glm::dvec3& offset) {
    const std::vector<glm::dvec2> prof = gearProfile(g);
    const auto m = static_cast<uint32_t>(prof.size());
    const auto layers = static_cast<uint32_t>(g.layers);
    const uint32_t base = static_cast<uint32_t>(s.points.size());
    const double twist = g.twistDeg * kPi / 180.0;
    for (uint32_t l = 0; l <= layers; ++l) {
        const double f = static_cast<double>(l) / static_cast<double>(layers) - 0.5;
        const double a = baseRad + hand * twist * f, ca = std::cos(a), sa = std::sin(a);
        for (const glm::dvec2& p : prof)
            s.points.push_back(
                offset + glm::dvec3(ca * p.x - sa * p.y, sa * p.x + ca * p.y, g.thickness * f));
    }
    auto id = [&](uint32_t l, uint32_t k) { return base + l * m + (k % m); };
    for (uint32_t l = 0; l < layers; ++l)
        for (uint32_t k = 0; k < m; ++k) {
            const uint32_t a = id(l, k), b = id(l, k + 1), c = id(l + 1, k + 1), d = id(l + 1, k);
            addTri(s, a, b, c);
            addTri(s, a, c, d);
        }
    const uint32_t cb = addPoint(s, offset + glm::dvec3(0, 0, -0.5 * g.thickness));
    const uint32_t ct = addPoint(s, offset + glm::dvec3(0, 0, 0.5 * g.thickness));
    for (uint32_t k = 0; k < m; ++k) {
        addTri(s, cb, id(0, k + 1), id(0, k));
        addTri(s, ct, id(layers, k), id(layers, k + 1));
    }
}

void checkGear(const GearParams& g) {
    if (g.teeth < 3) throw InputError(fmt::format("gear: teeth must be >= 3, got {}", g.teeth));
    if (!(g.rootRadius > 0.0 && g.rootRadius < g.outerRadius))
        throw InputError(fmt::format("gear: need 0 < root_radius ({}) < outer_radius ({})",
                                     g.rootRadius, g.outerRadius));
    if (!(g.thickness > 0.0))
        throw InputError(fmt::format("gear: thickness must be > 0, got {}", g.thickness));
    if (g.layers < 1) throw InputError(fmt::format("gear: layers must be >= 1, got {}", g.layers));
    if (!std::isfinite(g.twistDeg) || std::abs(g.twistDeg) > 360.0)
        throw InputError(fmt::format("gear: twist_deg must be in [-360, 360], got {}", g.twistDeg));
}

// TetGen switches we accept: each a letter with an optional numeric argument.
// Rejected: those needing other input (r refine, i insert, m metric, b/-), those changing
// the output structure we read (o2 second order, N/E/F suppress output, w weighted, d
// detect-only, I, g/k/v/J/n/f/e extra files), and chatty ones (V, h, H).
std::string checkedSwitches(const std::string& user, const std::string& name) {
    const std::string allowed = "pqaAYSTOMCcjXz";
    std::string out;
    for (size_t i = 0; i < user.size();) {
        const char c = user[i];
        if (c == '-' && i == 0) {  // a leading dash, as on TetGen's command line
            ++i;
            continue;
        }
        if (c == 'Q') {  // quiet is always on
            ++i;
            continue;
        }
        if (!std::isalpha(static_cast<unsigned char>(c)) || allowed.find(c) == std::string::npos)
            throw InputError(fmt::format(
                "{}: TetGen switch '{}' in \"{}\" is not supported (allowed: letters {} with "
                "numeric arguments, e.g. \"pq1.4a0.01\")",
                name, c, user, allowed));
        out += c;
        ++i;
        const size_t argStart = i;
        while (i < user.size() &&
               (std::isdigit(static_cast<unsigned char>(user[i])) || user[i] == '.' ||
                user[i] == '/' || user[i] == 'e' || user[i] == '-' || user[i] == '+')) {
            // An 'e' is an exponent only after a digit (else it would be TetGen's -e).
            if (user[i] == 'e' && !std::isdigit(static_cast<unsigned char>(out.back()))) break;
            out += user[i++];
        }
        // TetGen's refinement may never terminate for a radius-edge bound near 1 or below.
        if (c == 'q' && i > argStart) {
            const std::string arg = user.substr(argStart, i - argStart);
            const double v = std::strtod(arg.c_str(), nullptr);
            if (!(v >= kMinTetgenRadiusEdge))
                throw InputError(fmt::format(
                    "{}: TetGen switch 'q{}' asks for a radius-edge ratio below {}, which "
                    "TetGen may never reach (it refines forever); expected q{} or more",
                    name, arg, kMinTetgenRadiusEdge, kMinTetgenRadiusEdge));
        }
        // TetGen asserts (and dies) on a zero volume bound; say what is wrong instead.
        if (c == 'a' && i > argStart) {
            const double v = std::strtod(user.substr(argStart, i - argStart).c_str(), nullptr);
            if (!(v > 0.0))
                throw InputError(
                    fmt::format("{}: TetGen switch 'a{}' needs a maximum tet volume > 0", name,
                                user.substr(argStart, i - argStart)));
        }
    }
    if (out.find('p') == std::string::npos) out = "p" + out;
    if (out.find('z') == std::string::npos) out += "z";
    return out + "Q";
}

std::string tetgenErrorText(int code) {
    switch (code) {
        case 1:
            return "out of memory";
        case 2:
            return "internal error";
        case 3:
            return "the surface intersects itself";
        case 4:
            return "a very small input feature was detected (try a smaller T tolerance)";
        case 5:
            return "two very close input facets were detected (try Y)";
        case 10:
            return "invalid input or switches";
        default:
            return fmt::format("error code {}", code);
    }
}

// TetGen run in a child process. Debian's TetGen 1.5.0 frees its memory pools twice when it
// stops on an error (terminatetetgen() frees, then ~tetgenmesh frees again while the
// exception unwinds), which crashes the caller; it also prints its diagnoses with printf
// even under Q. A forked child isolates both: its stdout/stderr go to a temporary file the
// parent reads for the diagnosis, and the result comes back through a pipe.
struct TetgenRun {
    int code = 0;           // TetGen's error code (0 = ok)
    int signal = 0;         // the child died of this signal
    bool timedOut = false;  // killed after the time budget
    std::string printed;    // what TetGen printed
    int first = 0, corners = 4;
    std::vector<double> points;
    std::vector<int> tets;
};

bool writeAll(int fd, const void* data, size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        p += w;
        n -= static_cast<size_t>(w);
    }
    return true;
}

std::atomic<double>& timeLimit() {
    static std::atomic<double> seconds{300.0};
    return seconds;
}

// Reads fd to its end; false if the TetGen time budget ran out first.
bool readUntilDeadline(int fd, std::string& bytes) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(tetgenTimeLimit()));
    char buf[65536];
    while (true) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        if (left.count() <= 0) return false;
        pollfd p{fd, POLLIN, 0};
        const int ready = ::poll(&p, 1, static_cast<int>(std::min<int64_t>(left.count(), 1000)));
        if (ready < 0 && errno == EINTR) continue;
        if (ready == 0) continue;
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return true;
        bytes.append(buf, static_cast<size_t>(n));
    }
}

// The child's address space is capped at the memory budget, so TetGen fails with "out of
// memory" instead of paging the machine to death. (Not under AddressSanitizer, whose shadow
// memory reserves terabytes of address space.)
void limitChildMemory() {
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
    return;
#endif
#endif
    const rlim_t cap = static_cast<rlim_t>(memoryBudget()) + (rlim_t{1} << 30);
    rlimit lim{cap, cap};
    ::setrlimit(RLIMIT_AS, &lim);
#endif
}

TetgenRun runTetgenIsolated(tetgenio& in, std::string sw) {
    TetgenRun r;
    std::FILE* log = std::tmpfile();
    int fds[2];
    if (!log || ::pipe(fds) != 0) throw Error("TetGen: cannot create a pipe or temporary file");
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]);
        ::close(fds[1]);
        std::fclose(log);
        throw Error("TetGen: fork failed");
    }
    if (pid == 0) {
        ::close(fds[0]);
        limitChildMemory();
        ::dup2(::fileno(log), 1);
        ::dup2(::fileno(log), 2);
        tetgenio out;
        int code = 0;
        try {
            tetrahedralize(sw.data(), &in, &out);
        } catch (int c) {
            code = c;
        } catch (const std::bad_alloc&) {
            code = 1;
        } catch (...) {
            code = 2;
        }
        std::fflush(stdout);
        const int head[5] = {code, out.firstnumber, out.numberofcorners,
                             code ? 0 : out.numberofpoints, code ? 0 : out.numberoftetrahedra};
        bool ok = writeAll(fds[1], head, sizeof head);
        if (ok && !code && out.pointlist && out.numberofpoints > 0)
            ok = writeAll(fds[1], out.pointlist,
                          sizeof(double) * 3 * static_cast<size_t>(out.numberofpoints));
        if (ok && !code && out.tetrahedronlist && out.numberoftetrahedra > 0)
            ok = writeAll(fds[1], out.tetrahedronlist,
                          sizeof(int) * static_cast<size_t>(out.numberofcorners) *
                              static_cast<size_t>(out.numberoftetrahedra));
        ::_exit(ok ? 0 : 3);
    }
    ::close(fds[1]);
    std::string bytes;
    char buf[65536];
    r.timedOut = !readUntilDeadline(fds[0], bytes);
    ::close(fds[0]);
    if (r.timedOut) ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (r.timedOut) return r;
    std::rewind(log);
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, log)) > 0 && r.printed.size() < (1u << 20))
        r.printed.append(buf, n);
    std::fclose(log);
    if (WIFSIGNALED(status)) {
        r.signal = WTERMSIG(status);
        return r;
    }
    int head[5];
    if (bytes.size() < sizeof head) {
        r.code = 2;
        return r;
    }
    std::memcpy(head, bytes.data(), sizeof head);
    r.code = head[0];
    r.first = head[1];
    r.corners = head[2];
    if (r.code) return r;
    const auto np = static_cast<size_t>(std::max(head[3], 0));
    const auto nt = static_cast<size_t>(std::max(head[4], 0));
    const size_t need = sizeof head + sizeof(double) * 3 * np +
                        sizeof(int) * static_cast<size_t>(std::max(r.corners, 0)) * nt;
    if (bytes.size() != need) {
        r.code = 2;
        return r;
    }
    r.points.resize(3 * np);
    std::memcpy(r.points.data(), bytes.data() + sizeof head, sizeof(double) * 3 * np);
    r.tets.resize(static_cast<size_t>(r.corners) * nt);
    std::memcpy(r.tets.data(), bytes.data() + sizeof head + sizeof(double) * 3 * np,
                sizeof(int) * r.tets.size());
    return r;
}

// The lines of TetGen's output that explain an error, joined on one line.
std::string diagnosis(const std::string& text) {
    std::string out;
    size_t i = 0;
    while (i < text.size()) {
        size_t j = text.find('\n', i);
        if (j == std::string::npos) j = text.size();
        std::string line = text.substr(i, j - i);
        i = j + 1;
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
            line.pop_back();
        size_t b = 0;
        while (b < line.size() && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
        line = line.substr(b);
        if (line.empty() || line.rfind("Hint", 0) == 0 ||
            line.find("report this bug") != std::string::npos)
            continue;
        if (out.size() < 300) out += (out.empty() ? "" : " ") + line;
    }
    return out;
}

}  // namespace

SurfaceMesh makeTorusSurface(const TorusParams& p) {
    if (!(p.minorRadius > 0.0 && p.minorRadius < p.majorRadius))
        throw InputError(fmt::format("torus: need 0 < minor_radius ({}) < major_radius ({})",
                                     p.minorRadius, p.majorRadius));
    if (p.segmentsMajor < 3 || p.segmentsMinor < 3)
        throw InputError("torus: need at least 3 segments each way");
    SurfaceMesh s;
    const auto nu = static_cast<uint32_t>(p.segmentsMajor),
               nv = static_cast<uint32_t>(p.segmentsMinor);
    for (uint32_t i = 0; i < nu; ++i)
        for (uint32_t j = 0; j < nv; ++j) {
            const double u = 2.0 * kPi * i / nu, v = 2.0 * kPi * j / nv;
            const double rr = p.majorRadius + p.minorRadius * std::cos(v);
            s.points.push_back({rr * std::cos(u), rr * std::sin(u), p.minorRadius * std::sin(v)});
        }
    auto id = [&](uint32_t i, uint32_t j) { return (i % nu) * nv + (j % nv); };
    for (uint32_t i = 0; i < nu; ++i)
        for (uint32_t j = 0; j < nv; ++j) {
            // (∂/∂u × ∂/∂v) points outward.
            const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            addTri(s, a, b, c);
            addTri(s, a, c, d);
        }
    return s;
}

SurfaceMesh makeHollowSphereSurface(const HollowSphereParams& p) {
    if (!(p.innerRadius > 0.0 && p.innerRadius < p.outerRadius))
        throw InputError(
            fmt::format("hollow_sphere: need 0 < inner_radius ({}) < outer_radius ({})",
                        p.innerRadius, p.outerRadius));
    if (p.subdivisions < 0 || p.subdivisions > 6)
        throw InputError(
            fmt::format("hollow_sphere: subdivisions must be in [0, 6], got {}", p.subdivisions));
    SurfaceMesh s;
    appendIcosphere(s, p.outerRadius, p.subdivisions, false);
    appendIcosphere(s, p.innerRadius, p.subdivisions, true);
    s.holes.push_back({0, 0, 0});
    return s;
}

SurfaceMesh makeGearSurface(const GearParams& g) {
    checkGear(g);
    SurfaceMesh s;
    appendGear(s, g, 0.0, 1.0, glm::dvec3(0.0));
    return s;
}

SurfaceMesh makeTwoGearsSurface(const TwoGearsParams& p) {
    checkGear(p.gear);
    if (!(p.gap > 0.0)) throw InputError(fmt::format("two_gears: gap must be > 0, got {}", p.gap));
    if (!(p.gap < p.gear.outerRadius - p.gear.rootRadius))
        throw InputError(fmt::format(
            "two_gears: gap ({}) must be below the tooth height ({}) or the teeth do not "
            "interleave",
            p.gap, p.gear.outerRadius - p.gear.rootRadius));
    const double pitch = 2.0 * kPi / p.gear.teeth;
    const double d = p.gear.outerRadius + p.gear.rootRadius + p.gap;
    SurfaceMesh s;
    // Gear A shows the middle of a gap (0.75P) towards +x, gear B the middle of a tooth
    // (0.25P) towards −x; opposite hands keep them meshing at every height.
    appendGear(s, p.gear, -0.75 * pitch, 1.0, glm::dvec3(0.0));
    appendGear(s, p.gear, kPi - 0.25 * pitch, -1.0, glm::dvec3(d, 0, 0));
    return s;
}

double enclosedVolume(const SurfaceMesh& s) {
    double v = 0.0;
    for (const auto& f : s.faces)
        for (size_t k = 1; k + 1 < f.size(); ++k)
            v += glm::dot(s.points[f[0]], glm::cross(s.points[f[k]], s.points[f[k + 1]]));
    return v / 6.0;
}

void checkClosedSurface(const SurfaceMesh& s, const std::string& name) {
    if (s.points.empty() || s.faces.empty())
        throw InputError(FileLoc(name), "surface has no points or no faces");
    for (size_t i = 0; i < s.points.size(); ++i) {
        const glm::dvec3& p = s.points[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw InputError(FileLoc::elem(name, "point", static_cast<int64_t>(i)),
                             fmt::format("non-finite coordinate ({}, {}, {})", p.x, p.y, p.z));
    }
    std::unordered_map<uint64_t, uint32_t> edgeUse;
    edgeUse.reserve(s.faces.size() * 3);
    for (size_t fi = 0; fi < s.faces.size(); ++fi) {
        const auto& f = s.faces[fi];
        const FileLoc at = FileLoc::elem(name, "face", static_cast<int64_t>(fi));
        if (f.size() < 3)
            throw InputError(at, fmt::format("has {} vertices (need at least 3)", f.size()));
        for (size_t k = 0; k < f.size(); ++k) {
            if (f[k] >= s.points.size())
                throw InputError(
                    at, fmt::format("vertex index {} out of range [0, {})", f[k], s.points.size()));
            for (size_t l = 0; l < k; ++l)
                if (f[l] == f[k]) throw InputError(at, fmt::format("repeats vertex {}", f[k]));
        }
        for (size_t k = 0; k < f.size(); ++k) {
            const uint32_t a = f[k], b = f[(k + 1) % f.size()];
            const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
            ++edgeUse[key];
        }
    }
    for (const auto& [key, n] : edgeUse)
        if (n != 2) {
            const auto a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key);
            size_t face = 0;
            for (size_t fi = 0; fi < s.faces.size(); ++fi) {
                const auto& f = s.faces[fi];
                for (size_t k = 0; k < f.size(); ++k) {
                    const uint32_t x = f[k], y = f[(k + 1) % f.size()];
                    if (std::min(x, y) == a && std::max(x, y) == b) face = fi;
                }
            }
            throw InputError(
                FileLoc::elem(name, "face", static_cast<int64_t>(face)),
                fmt::format("edge ({}, {}) is used by {} face(s); a closed surface needs every "
                            "edge shared by exactly 2 faces ({})",
                            a, b, n, n < 2 ? "the surface has a hole" : "non-manifold edge"));
        }
}

void setTetgenTimeLimit(double seconds) { timeLimit().store(seconds); }

double tetgenTimeLimit() { return timeLimit().load(); }

namespace {

// A maximum tet volume (switch a) asks for at least (enclosed volume / bound) tets: refuse
// one that cannot fit in the memory budget before TetGen starts refining.
void checkVolumeBound(const SurfaceMesh& s, const std::string& sw, const std::string& name) {
    const size_t at = sw.find('a');
    if (at == std::string::npos) return;
    const double bound = std::strtod(sw.c_str() + at + 1, nullptr);
    if (!(bound > 0.0)) return;  // a bare 'a' takes the bounds from the input
    // TetGen keeps roughly this many bytes per tet (tet record, points, pools).
    constexpr double kBytesPerTet = 256.0;
    const double tets = std::abs(enclosedVolume(s)) / bound;
    const double budget = static_cast<double>(memoryBudget()) / kBytesPerTet;
    if (tets > budget)
        throw InputError(
            FileLoc(name),
            fmt::format("TetGen switch 'a{:g}' asks for at least {:.3g} tets (enclosed "
                        "volume {:.6g} / {:g}), more than the {:.3g} the memory "
                        "budget of {} allows (--max-memory); expected a larger "
                        "maximum volume",
                        bound, tets, std::abs(enclosedVolume(s)), bound, budget,
                        formatBytes(memoryBudget())));
}

}  // namespace

TetMesh tetrahedralize(const SurfaceMesh& s, const std::string& switches, const std::string& name,
                       const LoadOptions& opt, LoadReport* report) {
    checkClosedSurface(s, name);
    std::string sw = checkedSwitches(switches, name);
    checkVolumeBound(s, sw, name);
    if (s.points.size() > static_cast<size_t>(std::numeric_limits<int>::max() / 3) ||
        s.faces.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
        throw InputError(FileLoc(name), "surface too large for TetGen");

    tetgenio in;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(s.points.size());
    in.pointlist = new REAL[s.points.size() * 3];
    for (size_t i = 0; i < s.points.size(); ++i) {
        in.pointlist[3 * i] = s.points[i].x;
        in.pointlist[3 * i + 1] = s.points[i].y;
        in.pointlist[3 * i + 2] = s.points[i].z;
    }
    in.numberoffacets = static_cast<int>(s.faces.size());
    in.facetlist = new tetgenio::facet[s.faces.size()];
    for (size_t i = 0; i < s.faces.size(); ++i) {
        tetgenio::facet& f = in.facetlist[i];
        tetgenio::init(&f);
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        tetgenio::init(&f.polygonlist[0]);
        f.polygonlist[0].numberofvertices = static_cast<int>(s.faces[i].size());
        f.polygonlist[0].vertexlist = new int[s.faces[i].size()];
        for (size_t k = 0; k < s.faces[i].size(); ++k)
            f.polygonlist[0].vertexlist[k] = static_cast<int>(s.faces[i][k]);
    }
    if (!s.holes.empty()) {
        in.numberofholes = static_cast<int>(s.holes.size());
        in.holelist = new REAL[s.holes.size() * 3];
        for (size_t i = 0; i < s.holes.size(); ++i) {
            in.holelist[3 * i] = s.holes[i].x;
            in.holelist[3 * i + 1] = s.holes[i].y;
            in.holelist[3 * i + 2] = s.holes[i].z;
        }
    }

    const TetgenRun run = runTetgenIsolated(in, sw);
    if (run.timedOut)
        throw InputError(FileLoc(name),
                         fmt::format("TetGen did not finish within its time budget of {:g} s "
                                     "with switches \"{}\" and was stopped; expected switches "
                                     "whose quality (q) and volume (a) bounds the surface can "
                                     "meet (raise the budget with --tetgen-seconds)",
                                     tetgenTimeLimit(), sw));
    if (run.signal != 0) {
        // TetGen 1.5.0 crashes while stopping on an error (see runTetgenIsolated), so its
        // own printout is all that says why.
        const std::string why = diagnosis(run.printed);
        throw InputError(FileLoc(name),
                         fmt::format("TetGen failed with switches \"{}\": {} (TetGen stopped "
                                     "with signal {})",
                                     sw,
                                     why.empty() ? "the surface is probably self-intersecting or "
                                                   "nearly degenerate"
                                                 : why,
                                     run.signal));
    }
    if (run.code != 0) {
        const std::string why = diagnosis(run.printed);
        throw InputError(FileLoc(name), fmt::format("TetGen failed with switches \"{}\": {}{}", sw,
                                                    tetgenErrorText(run.code),
                                                    why.empty() ? "" : " (" + why + ")"));
    }
    if (run.tets.empty())
        throw InputError(FileLoc(name), fmt::format("TetGen produced no tetrahedra with switches "
                                                    "\"{}\" (is the surface closed?)",
                                                    sw));
    if (run.corners != 4)
        throw InputError(FileLoc(name), "TetGen produced higher-order tets (switch o2)");

    TetMesh mesh;
    const size_t np = run.points.size() / 3;
    setPointsXyz(mesh, run.points);
    const size_t nt = run.tets.size() / 4;
    mesh.tets.resize(nt);
    const int first = run.first;
    for (size_t t = 0; t < nt; ++t) {
        for (size_t k = 0; k < 4; ++k) {
            const int v = run.tets[4 * t + k] - first;
            TETRAST_CHECK(v >= 0 && static_cast<size_t>(v) < np);
            mesh.tets[t][k] = static_cast<uint32_t>(v);
        }
        // TetGen's orientation convention differs from ours; orient by signed volume here
        // so validation counts only genuine repairs.
        if (mesh.signedVolume(t) < 0.0) std::swap(mesh.tets[t][2], mesh.tets[t][3]);
    }
    LoadReport local;
    LoadReport& rep = report ? *report : local;
    rep = {};
    rep.tetsRead = nt;
    validateMesh(mesh, opt, rep, name);
    return mesh;
}

namespace {

// A generated structured mesh with the field `f` stored as `fieldName`, validated.
TetMesh withFieldValidated(TetMesh mesh, int split, const AnalyticField& f,
                           const std::string& fieldName, LoadReport* report, const char* name) {
    applyField(mesh, f, fieldName);
    LoadReport local;
    LoadReport& rep = report ? *report : local;
    rep = {};
    rep.tetsRead = mesh.tetCount();
    LoadOptions opt;
    opt.split = split;
    validateMesh(mesh, opt, rep, name);
    return mesh;
}

}  // namespace

TetMesh generateGrid(const GridDims& n, const glm::dvec3& lo, const glm::dvec3& hi, int split,
                     const AnalyticField& f, const std::string& fieldName, LoadReport* report) {
    if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
        throw InputError("grid: bounds need min < max on every axis");
    requireGridMemory(n.ni, n.nj, n.nk, split, 1, FileLoc("grid"));
    return withFieldValidated(makeGrid(n, lo, hi, split), split, f, fieldName, report, "grid");
}

TetMesh generateHoledGrid(const HoledGridParams& p, const AnalyticField& f,
                          const std::string& fieldName, LoadReport* report) {
    return withFieldValidated(makeHoledGrid(p), p.split, f, fieldName, report, "holed_grid");
}

}  // namespace tetrast::tetra
