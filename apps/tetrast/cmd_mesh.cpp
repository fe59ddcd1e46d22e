// `tetrast mesh info|convert|generate`: inspect, convert and generate meshes.
// Inputs: a scene (.json: its mesh object), a surface (.off/.ply/.stl, tetrahedralized
// with TetGen), or a mesh file readMesh knows (.vtk, .node/.ele). Errors are InputErrors
// (exit 1); malformed options are UsageErrors (exit 2).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/scene/json_lines.h"
#include "apps/scene/scene.h"
#include "apps/tetrast/commands.h"
#include "core/error.h"
#include "core/tet_mesh.h"
#include "tetra/mesh/generators.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/surface_io.h"

namespace tetrast::cli {

namespace fs = std::filesystem;
using nlohmann::json;
// Info objects keep their keys in a readable order (vertices, tets, ...).
using ojson = nlohmann::ordered_json;

namespace {

struct InputOptions {
    std::string input;
    bool strict = false;
    int split = 5;
    std::string scalar;
    std::string tetgen = tetra::kDefaultTetgenSwitches;
    CLI::Option* splitOpt = nullptr;  // to tell given options from defaults
    CLI::Option* scalarOpt = nullptr;
    CLI::Option* tetgenOpt = nullptr;
};

void addInputOptions(CLI::App* c, InputOptions& o) {
    c->add_option("input", o.input, "scene (.json), surface (.off/.ply/.stl) or mesh file")
        ->required();
    c->add_flag("--strict", o.strict,
                "make every repair (degenerate, inverted, duplicate) an error");
    o.splitOpt =
        c->add_option("--split", o.split, "tets per hexahedron for structured mesh files (5 or 6)")
            ->check(CLI::IsMember({5, 6}));
    o.scalarOpt = c->add_option("--scalar", o.scalar, "scalar field to make active (mesh files)");
    o.tetgenOpt = c->add_option("--tetgen", o.tetgen, "TetGen switches for surface inputs");
}

bool isScene(const fs::path& p) {
    std::string e = p.extension().string();
    for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return e == ".json";
}

TetMesh loadInput(const InputOptions& o, tetra::LoadReport& rep) {
    const fs::path in(o.input);
    // Options that the input kind would ignore are usage errors, not silently dropped.
    auto reject = [&](const CLI::Option* opt, const char* why) {
        if (opt && opt->count() > 0)
            throw UsageError(fmt::format("{} does not apply to {}", opt->get_name(), why));
    };
    if (isScene(in)) {
        reject(o.splitOpt, "a scene (set \"split\" in its mesh object)");
        reject(o.scalarOpt, "a scene (set \"scalar\" in its mesh object)");
        reject(o.tetgenOpt, "a scene (set \"tetgen\" in its mesh object)");
        return scene::loadSceneFileMesh(in, &rep, o.strict);
    }
    if (tetra::isSurfaceFile(in)) {
        reject(o.splitOpt, "a surface (TetGen makes the tets)");
        json obj = {{"surface", fs::absolute(in).string()}, {"tetgen", o.tetgen}};
        if (!o.scalar.empty()) obj["scalar"] = o.scalar;
        return scene::loadMeshObject(obj, fs::current_path(), in.string(), &rep, o.strict);
    }
    reject(o.tetgenOpt, "a mesh file (only surfaces .off/.ply/.stl are tetrahedralized)");
    tetra::LoadOptions opt;
    opt.split = o.split;
    opt.field = o.scalar;
    opt.strict = o.strict;
    return tetra::readMesh(in, opt, &rep);
}

ojson meshInfo(const TetMesh& m, const tetra::LoadReport& rep) {
    const MeshTopology topo = buildTopology(m);
    const Bounds3 b = m.bounds();
    double minEdge = std::numeric_limits<double>::infinity(), maxEdge = 0.0, volume = 0.0;
    for (size_t t = 0; t < m.tetCount(); ++t) {
        const Tet& v = m.tets[t];
        for (size_t i = 0; i < 4; ++i)
            for (size_t j = i + 1; j < 4; ++j) {
                const double l = glm::length(m.position(v[i]) - m.position(v[j]));
                minEdge = std::min(minEdge, l);
                maxEdge = std::max(maxEdge, l);
            }
        volume += m.signedVolume(t);
    }
    ojson j;
    j["vertices"] = m.vertexCount();
    j["tets"] = m.tetCount();
    j["boundary_faces"] = topo.boundary.size();
    j["components"] = topo.componentCount;
    j["convex"] = topo.convex;
    if (b.valid())
        j["bbox"] = ojson::array(
            {ojson::array({b.lo.x, b.lo.y, b.lo.z}), ojson::array({b.hi.x, b.hi.y, b.hi.z})});
    else
        j["bbox"] = nullptr;
    if (m.hasScalar() && m.vertexCount() > 0) {
        const auto s = m.scalar();
        double lo = s[0], hi = s[0];
        for (double v : s) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        j["scalar"] = m.fields[static_cast<size_t>(m.activeField)].name;
        j["scalar_min"] = lo;
        j["scalar_max"] = hi;
    } else {
        j["scalar"] = nullptr;
        j["scalar_min"] = nullptr;
        j["scalar_max"] = nullptr;
    }
    ojson fields = ojson::array();
    for (const auto& f : m.fields) fields.push_back(f.name);
    j["fields"] = fields;
    j["min_edge"] = m.tetCount() ? ojson(minEdge) : ojson(nullptr);
    j["max_edge"] = m.tetCount() ? ojson(maxEdge) : ojson(nullptr);
    j["volume"] = volume;
    j["tets_read"] = rep.tetsRead;
    j["degenerate_tets_removed"] = rep.degenerateTetsRemoved;
    j["inverted_tets_fixed"] = rep.invertedTetsFixed;
    j["duplicate_vertices_merged"] = rep.duplicateVerticesMerged;
    j["cells_skipped"] = rep.cellsSkipped;
    return j;
}

std::string showValue(const ojson& v) {
    if (v.is_array()) {
        std::string s = "[";
        for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + showValue(v[i]);
        return s + "]";
    }
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_float()) return fmt::format("{:.9g}", v.get<double>());
    return v.dump();
}

void printInfo(const ojson& j, const std::string& source) {
    std::printf("%-26s %s\n", "source:", source.c_str());
    for (const auto& [k, v] : j.items())
        std::printf("%-26s %s\n", (k + ":").c_str(), showValue(v).c_str());
}

// Comma-separated numbers for --n / --bounds (malformed: a usage error).
std::vector<double> numberList(const std::string& opt, const std::string& text) {
    std::vector<double> out;
    size_t i = 0;
    while (i <= text.size()) {
        size_t j = text.find(',', i);
        if (j == std::string::npos) j = text.size();
        const std::string tok = text.substr(i, j - i);
        size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(tok, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (tok.empty() || used != tok.size() || !std::isfinite(v))
            throw UsageError(
                fmt::format("{}: '{}' is not a comma-separated list of numbers", opt, text));
        out.push_back(v);
        i = j + 1;
    }
    return out;
}

json parseValue(const std::string& text, const std::string& what) {
    try {
        return scene::parseJsonWithPositions(text, what).value;
    } catch (const InputError&) {
        return text;  // not JSON: a plain string
    }
}

struct GenerateOptions {
    std::string kind;
    std::string out;
    std::string n, bounds, field, tetgen, scalar, surface;
    int split = 0;
    bool strict = false, json = false;
    std::vector<std::string> params;
};

void runGenerate(const GenerateOptions& g) {
    json obj;
    if (g.kind == "surface") {
        if (g.surface.empty()) throw UsageError("mesh generate surface: needs --surface FILE");
        obj["surface"] = fs::absolute(g.surface).string();
    } else {
        if (!g.surface.empty())
            throw UsageError("mesh generate: --surface applies only to KIND surface");
        obj["generate"] = g.kind;
    }
    if (!g.n.empty()) {
        const auto v = numberList("--n", g.n);
        json arr = json::array();
        for (double d : v) {
            if (d != std::floor(d) || std::abs(d) > 1e9)
                throw UsageError(fmt::format("--n: '{}' is not a list of integers", g.n));
            arr.push_back(static_cast<int64_t>(d));
        }
        if (arr.size() == 1)
            obj["n"] = arr[0];
        else
            obj["n"] = arr;
    }
    if (!g.bounds.empty()) {
        const auto v = numberList("--bounds", g.bounds);
        if (v.size() != 6)
            throw UsageError(fmt::format(
                "--bounds: expected 6 numbers xmin,ymin,zmin,xmax,ymax,zmax, got {}", v.size()));
        obj["bounds"] = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    }
    if (!g.field.empty()) obj["field"] = parseValue(g.field, "--field");
    if (!g.tetgen.empty()) obj["tetgen"] = g.tetgen;
    if (!g.scalar.empty()) obj["scalar"] = g.scalar;
    if (g.split) obj["split"] = g.split;
    for (const std::string& p : g.params) {
        const size_t eq = p.find('=');
        if (eq == std::string::npos || eq == 0)
            throw UsageError(fmt::format("--param: expected KEY=VALUE, got '{}'", p));
        const std::string key = p.substr(0, eq);
        if (obj.contains(key)) throw UsageError(fmt::format("--param: key '{}' given twice", key));
        obj[key] = parseValue(p.substr(eq + 1), "--param");
    }
    tetra::LoadReport rep;
    const TetMesh mesh =
        scene::loadMeshObject(obj, fs::current_path(), "mesh generate", &rep, g.strict);
    tetra::writeMesh(g.out, mesh);
    if (g.json) {
        ojson j = meshInfo(mesh, rep);
        j["output"] = g.out;
        std::printf("%s\n", j.dump().c_str());
    } else {
        std::printf("wrote %s: %zu vertices, %zu tets\n", g.out.c_str(), mesh.vertexCount(),
                    mesh.tetCount());
    }
}

// Writes the mesh, or its boundary surface for a surface format, and returns the summary
// of what the file holds: "N triangles, V vertices" or "V vertices, T tets".
std::string writeAny(const fs::path& out, const TetMesh& mesh) {
    if (tetra::isSurfaceFile(out)) {
        // The boundary surface of the mesh.
        const MeshTopology topo = buildTopology(mesh);
        tetra::SurfaceMesh s;
        std::vector<uint32_t> remap(mesh.vertexCount(), kNoTet);
        for (const BoundaryFace& f : topo.boundary) {
            std::vector<uint32_t> face;
            for (uint32_t v : boundaryFaceVertices(mesh, f)) {
                if (remap[v] == kNoTet) {
                    remap[v] = static_cast<uint32_t>(s.points.size());
                    s.points.push_back(mesh.position(v));
                }
                face.push_back(remap[v]);
            }
            s.faces.push_back(face);
        }
        tetra::writeSurface(out, s);
        size_t triangles = 0;
        for (const auto& f : s.faces) triangles += f.size() - 2;
        return fmt::format("{} triangles, {} vertices (the boundary of {} tets)", triangles,
                           s.points.size(), mesh.tetCount());
    }
    tetra::writeMesh(out, mesh);
    return fmt::format("{} vertices, {} tets", mesh.vertexCount(), mesh.tetCount());
}

}  // namespace

void addMeshCommands(CLI::App& app) {
    CLI::App* mesh = app.add_subcommand("mesh", "inspect, convert and generate meshes");
    mesh->require_subcommand(1);

    auto infoOpt = std::make_shared<InputOptions>();
    auto infoJson = std::make_shared<bool>(false);
    CLI::App* info = mesh->add_subcommand("info", "print mesh statistics");
    addInputOptions(info, *infoOpt);
    info->add_flag("--json", *infoJson, "print one JSON object");
    info->callback([infoOpt, infoJson] {
        tetra::LoadReport rep;
        const TetMesh m = loadInput(*infoOpt, rep);
        const ojson j = meshInfo(m, rep);
        if (*infoJson) {
            ojson k = j;
            k["source"] = infoOpt->input;
            std::printf("%s\n", k.dump().c_str());
        } else {
            printInfo(j, infoOpt->input);
        }
    });

    auto convOpt = std::make_shared<InputOptions>();
    auto convOut = std::make_shared<std::string>();
    CLI::App* conv = mesh->add_subcommand(
        "convert",
        "convert a mesh (format by extension: .vtk, .node/.ele; .off/.ply/.stl "
        "write the boundary surface)");
    addInputOptions(conv, *convOpt);
    conv->add_option("output", *convOut, "output file")->required();
    conv->callback([convOpt, convOut] {
        tetra::LoadReport rep;
        const TetMesh m = loadInput(*convOpt, rep);
        const std::string what = writeAny(*convOut, m);
        std::printf("wrote %s: %s\n", convOut->c_str(), what.c_str());
    });

    auto gen = std::make_shared<GenerateOptions>();
    CLI::App* g = mesh->add_subcommand(
        "generate",
        "generate a mesh (options as in the scene's mesh object, docs/scene-format.md)");
    g->add_option("kind", gen->kind,
                  "grid, holed_grid, torus, hollow_sphere, gear, two_gears or surface")
        ->required()
        ->check(CLI::IsMember(
            {"grid", "holed_grid", "torus", "hollow_sphere", "gear", "two_gears", "surface"}));
    g->add_option("-o,--output", gen->out, "output mesh file (.vtk, .node, .ele)")->required();
    g->add_option("--n", gen->n, "grid points per axis: N or NI,NJ,NK");
    g->add_option("--bounds", gen->bounds, "grid bounds: xmin,ymin,zmin,xmax,ymax,zmax");
    g->add_option("--field", gen->field,
                  "analytic field: a type name (constant, linear, sphere, gaussians, orbital) "
                  "or a JSON field object");
    g->add_option("--split", gen->split, "grid: tets per cell (5 or 6)")
        ->check(CLI::IsMember({5, 6}));
    g->add_option("--tetgen", gen->tetgen, "TetGen switches, e.g. pq1.4a0.01");
    g->add_option("--scalar", gen->scalar, "name of the generated field (default: scalar)");
    g->add_option("--surface", gen->surface, "KIND surface: the .off/.ply/.stl file");
    g->add_option("--param", gen->params,
                  "KEY=VALUE of the mesh object (e.g. teeth=16, twist_deg=30); repeatable");
    g->add_flag("--strict", gen->strict, "make every repair an error");
    g->add_flag("--json", gen->json, "print the mesh info of the result as one JSON object");
    g->callback([gen] { runGenerate(*gen); });
}

}  // namespace tetrast::cli
