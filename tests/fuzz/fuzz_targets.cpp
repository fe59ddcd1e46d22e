// libFuzzer entry points for every parser of user input. TETRAST_FUZZ_TARGET (set per
// binary by tests/fuzz/CMakeLists.txt) picks the parser. The contract under test: any input
// either parses or raises one of our errors (tetrast::Error: located InputError,
// UnsupportedError); a crash, a sanitizer report, an internal check, any other exception
// (std::bad_alloc, std::out_of_range, a JSON library error, ...), a hang or an allocation
// beyond libFuzzer's -rss_limit_mb is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <string_view>

#include "apps/scene/experiment.h"
#include "apps/scene/scene.h"
#include "core/error.h"
#include "core/limits.h"
#include "pipeline/combiners.h"
#include "pipeline/fragment_program.h"
#include "pipeline/texture_shader.h"
#include "pipeline/vertex_program.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/surface_io.h"

namespace {

namespace fs = std::filesystem;
using namespace tetrast;

// Readers take paths: each input is written to a private directory in /dev/shm (memory).
const fs::path& scratchDir() {
    static const fs::path d = [] {
        const fs::path base =
            fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
        fs::path p = base / ("tetrast_fuzz_" + std::to_string(::getpid()));
        fs::create_directories(p);
        return p;
    }();
    return d;
}

fs::path put(const std::string& name, std::string_view bytes) {
    const fs::path p = scratchDir() / name;
    std::ofstream(p, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
}

// Two files in one input: the part before the first separator line and the part after it.
std::pair<std::string_view, std::string_view> split2(std::string_view in, std::string_view sep) {
    const size_t at = in.find(sep);
    if (at == std::string_view::npos) return {in, {}};
    return {in.substr(0, at), in.substr(at + sep.size())};
}

tetra::LoadOptions options() {
    tetra::LoadOptions o;
    o.validate = true;
    return o;
}

void mesh(std::string_view in, const char* ext) {
    tetra::readMesh(put(std::string("in") + ext, in), options());
}

void tetgen(std::string_view in) {
    const auto [node, ele] = split2(in, "\n===\n");
    put("in.ele", ele);
    tetra::readMesh(put("in.node", node), options());
}

void plot3d(std::string_view in) {
    const auto [xyz, q] = split2(in, "Q===");
    const fs::path qf = q.empty() ? fs::path() : put("in.q", q);
    tetra::readPlot3d(put("in.xyz", xyz), qf, "", options());
}

// Raw: 3 bytes of dims (2..17 points per axis), 1 byte of type, 1 byte of flags, the data.
void raw(std::string_view in) {
    if (in.size() < 5) return;
    tetra::RawVolume v;
    for (size_t a = 0; a < 3; ++a) v.dims[a] = 2 + static_cast<uint8_t>(in[a]) % 16;
    v.type = static_cast<tetra::RawType>(static_cast<uint8_t>(in[3]) % 8);
    v.bigEndian = (in[4] & 1) != 0;
    tetra::readRaw(put("in.raw", in.substr(5)), v, options());
}

void surface(std::string_view in, const char* ext) {
    tetra::readSurface(put(std::string("in") + ext, in));
}

void vertexProgram(std::string_view in) { pipeline::assembleVertexProgram(in, "in.vp"); }
void fragmentProgram(std::string_view in) { pipeline::assembleFragmentProgram(in, "in.fp"); }
void combiners(std::string_view in) { pipeline::parseRegisterCombiners(in, "in.rc"); }
void textureShader(std::string_view in) { pipeline::parseTextureShaderText(in, "in.ts"); }

void scene(std::string_view in) { scene::parseScene(std::string(in), scratchDir() / "in.json"); }
void experiment(std::string_view in) {
    scene::parseExperiment(std::string(in), scratchDir() / "in.json");
}

using Target = std::function<void(std::string_view)>;

const Target& target() {
    static const std::map<std::string, Target> all = {
        {"tetgen", tetgen},
        {"vtk", [](std::string_view in) { mesh(in, ".vtk"); }},
        {"vtu", [](std::string_view in) { mesh(in, ".vtu"); }},
        {"gmsh", [](std::string_view in) { mesh(in, ".msh"); }},
        {"ucd", [](std::string_view in) { mesh(in, ".inp"); }},
        {"plot3d", plot3d},
        {"raw", raw},
        {"off", [](std::string_view in) { surface(in, ".off"); }},
        {"ply", [](std::string_view in) { surface(in, ".ply"); }},
        {"stl", [](std::string_view in) { surface(in, ".stl"); }},
        {"vp", vertexProgram},
        {"arbvp", vertexProgram},
        {"arbfp", fragmentProgram},
        {"rc", combiners},
        {"ts", textureShader},
        {"scene", scene},
        {"experiment", experiment},
    };
    static const Target& t = all.at(TETRAST_FUZZ_TARGET);
    return t;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // Far below libFuzzer's default 2 GiB RSS limit: the budget check must fire first.
    setMemoryBudget(uint64_t{256} << 20);
    target();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        target()(std::string_view(reinterpret_cast<const char*>(data), size));
    } catch (const tetrast::Error&) {
        // A located error of ours: the expected outcome for bad input.
    }
    return 0;
}
