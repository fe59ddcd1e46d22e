// Mesh file dispatch by extension and the legacy VTK writer (tetra/mesh/mesh_io.h). The
// format readers live beside it in tetra/mesh/: tetgen.cpp, vtk.cpp, vtu.cpp, plot3d.cpp
// (PLOT3D and raw), gmsh.cpp and ucd.cpp; validation in validate.cpp.
#include "tetra/mesh/mesh_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "tetra/mesh/io_detail.h"

namespace tetrast::tetra {

namespace {

std::string lowerExtension(const std::filesystem::path& p) {
    std::string e = p.extension().string();
    for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

}  // namespace

TetMesh readMesh(const std::filesystem::path& file, const LoadOptions& opt, LoadReport* report) {
    LoadReport local;
    LoadReport& rep = report ? *report : local;
    rep = {};
    const std::string name = file.string();
    const std::string ext = lowerExtension(file);
    if (!std::filesystem::exists(file) && ext != ".node" && ext != ".ele")
        throw InputError(FileLoc(name), "no such file");
    detail::checkSplit(opt.split, name);
    TetMesh mesh;
    if (ext == ".node" || ext == ".ele") {
        mesh = detail::readTetgen(file, opt, rep);
    } else if (ext == ".vtk") {
        mesh = detail::readVtkLegacy(file, opt, rep);
    } else if (ext == ".msh") {
        mesh = detail::readGmsh(file, opt, rep);
    } else if (ext == ".inp") {
        mesh = detail::readAvsUcd(file, opt, rep);
    } else if (ext == ".vtu") {
        mesh = detail::readVtu(file, opt, rep);
    } else if (ext == ".raw") {
        throw InputError(FileLoc(name),
                         "a raw volume needs its dims and type: use a scene "
                         "'raw' object ({\"raw\": {\"file\", \"dims\", \"type\"}})");
    } else if (ext == ".bin" || ext == ".xyz" || ext == ".q" || ext == ".p3d") {
        throw InputError(FileLoc(name),
                         "PLOT3D needs the XYZ and Q pair: use a scene 'plot3d' "
                         "object ({\"plot3d\": {\"xyz\", \"q\", \"function\"}})");
    } else {
        throw InputError(
            FileLoc(name),
            fmt::format("unknown mesh format '{}', expected .node/.ele (TetGen), "
                        ".vtk (legacy VTK), .vtu (VTK XML), .msh (Gmsh 2 ASCII) or .inp (AVS UCD)",
                        ext));
    }
    if (opt.validate) validateMesh(mesh, opt, rep, name);
    if (!opt.field.empty()) {
        try {
            mesh.selectField(opt.field);
        } catch (const InputError& e) {
            throw InputError(FileLoc(name), e.message());
        }
    }
    return mesh;
}

void writeMesh(const std::filesystem::path& file, const TetMesh& mesh) {
    const std::string ext = lowerExtension(file);
    if (ext == ".node" || ext == ".ele") {
        std::filesystem::path node = file, ele = file;
        node.replace_extension(".node");
        ele.replace_extension(".ele");
        detail::writeTetgen(node, ele, mesh);
    } else if (ext == ".vtk") {
        detail::writeVtkLegacy(file, mesh);
    } else {
        throw InputError(FileLoc(file.string()),
                         fmt::format("cannot write mesh format '{}', expected .node/.ele (TetGen) "
                                     "or .vtk (legacy VTK ASCII)",
                                     ext));
    }
}

namespace detail {

void writeVtkLegacy(const std::filesystem::path& file, const TetMesh& mesh) {
    fmt::memory_buffer out;
    auto it = std::back_inserter(out);
    const size_t n = mesh.vertexCount(), nt = mesh.tetCount();
    fmt::format_to(it,
                   "# vtk DataFile Version 3.0\ntetrast mesh\nASCII\nDATASET "
                   "UNSTRUCTURED_GRID\nPOINTS {} double\n",
                   n);
    // {} prints the shortest text that reads back to the same double, so files round-trip.
    for (size_t i = 0; i < n; ++i)
        fmt::format_to(it, "{} {} {}\n", mesh.x[i], mesh.y[i], mesh.z[i]);
    fmt::format_to(it, "CELLS {} {}\n", nt, 5 * nt);
    for (const Tet& t : mesh.tets) fmt::format_to(it, "4 {} {} {} {}\n", t[0], t[1], t[2], t[3]);
    fmt::format_to(it, "CELL_TYPES {}\n", nt);
    for (size_t t = 0; t < nt; ++t) fmt::format_to(it, "10\n");
    if (!mesh.fields.empty()) {
        fmt::format_to(it, "POINT_DATA {}\n", n);
        for (const auto& f : mesh.fields) {
            fmt::format_to(it, "SCALARS {} double 1\nLOOKUP_TABLE default\n", encodeName(f.name));
            for (double v : f.values) fmt::format_to(it, "{}\n", v);
        }
    }
    writeFileBytes(file, std::string_view(out.data(), out.size()));
}

}  // namespace detail

}  // namespace tetrast::tetra
