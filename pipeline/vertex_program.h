// Programmable vertex stage: decoded NV_vertex_program 1.0/1.1, NV vertex state programs
// (VSP1.0) and ARB_vertex_program 1.0, and a batch interpreter over SoA lanes.
// Sources: OpenGL-Registry extensions/NV/NV_vertex_program.txt, NV_vertex_program1_1.txt,
// extensions/ARB/ARB_vertex_program.txt; our docs/pipeline.md §2.
//
// Arithmetic (knobs.h VertexKnobs):
//  - NV programs: binary32 round-toward-zero with denormals flushed on input and output
//    (vp.nv_arith = rtz, the gf3/nv3x/nv40 default), NV special-value rules: 0·x = +0 for every
//    x (incl. Inf/NaN), SLT/SGE use the total order −NaN < −Inf < … < −0 < +0 < … < +Inf <
//    +NaN, while MIN/MAX/ABS/LIT evaluate their RTL with IEEE comparisons (so MIN(−0, +0) =
//    +0, ABS(−0) = −0, LIT keeps −0 and NaN through its clamps); NaN results, computed or
//    selected, are +NaN (0x7FC00000), RSQ of |x|, RCP(±0) = ±Inf.
//  - ARB programs: binary32 round-to-nearest-even by default (vp.arb_arith), IEEE special
//    values (0·Inf = NaN, IEEE comparisons), denormals kept unless round-toward-zero is chosen.
//  - `exact` profile: binary64 round-to-nearest-even with the language's special-value rules.
//  - RCP/RSQ: correctly rounded in the ALU's mode (vp.rcp = exact) or with the last mantissa
//    bit truncated, |rel err| < 2^-22 (vp.rcp = approx22).
//  - EXP.z/LOG.z/LIT power: binary64 software exp2/log2 rounded into the ALU's format
//    (vp.explog = accurate), or those values with the deterministic perturbation
//    −c·4f(1−f) (EXP, f = fraction) / +c·4(m−1)(2−m) (LOG, m = mantissa), c = 2^-11 − 2^-17,
//    just inside the spec's 2^-11 bound and exact at integers / powers of two
//    (vp.explog = spec_worst).  EX2/LG2/POW (ARB): the accurate routines.
// Data moves (MOV, SWZ, DST's copied components) read a denormal as 0 (sign kept) in an ALU
// that flushes denormals (vp.denorm_moves = flush, the spec's rule) or copy it (keep); every
// other pattern, NaN included, is copied.  Negation flips the sign bit.
// Where the specs leave freedom we chose (docs/spec-choices.md lists every such choice and
// its knob):
//  - relative reads outside c[0..95] (NV) or outside the ARB array read (0, 0, 0, 0);
//  - ARL clamps floor(s) to ±2^20 (NaN → out of range), enough for every offset;
//  - unwritten outputs are (0, 0, 0, 1); XPD leaves the destination's w unchanged;
//  - LIT/POW with exponent 0 give 1 (GL 0^0 = 1) also under IEEE (ARB) multiplication;
//  - binary64 RSQ is 1/sqrt(x) with two IEEE roundings (within 1 ulp);
//  - ARB program.env[i] is the same storage as NV c[i] (the NV/ARB interaction).
// Unsupported: vertex blending (modelview[n>0], vertex.weight[n>0], matrix palettes),
// OPTION NV_vertex_program2 / other options (load error).
#pragma once

#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/knobs.h"
#include "pipeline/profile.h"
#include "pipeline/stages.h"

namespace tetrast::pipeline {

constexpr int kVpAttribs = 16;  // v[0..15]
constexpr int kVpParams = 96;   // c[0..95] / program.env / program.local / ARB slots
constexpr int kVpTemps = 12;    // R0..R11 (ARB: MAX_PROGRAM_TEMPORARIES = 12)
constexpr int kVpOutputs = 15;  // o[HPOS] .. o[TEX7]
constexpr int kVpMaxInstructions = 128;
constexpr int kVpMaxInstructionsPositionInvariant = 124;  // NV_vertex_program1_1
constexpr int kVpTrackedBlocks = kVpParams / 4;
constexpr int kVpTextureUnits = 8;
constexpr int kVpProgramMatrices = 8;  // MATRIXi_NV / state.matrix.program[i]

enum class VpLanguage : uint8_t { NV10, NV11, NVState10, ARB10 };

enum class VpOpcode : uint8_t {
    ABS,
    ADD,
    ARL,
    DP3,
    DP4,
    DPH,
    DST,
    EX2,
    EXP,
    FLR,
    FRC,
    LG2,
    LIT,
    LOG,
    MAD,
    MAX,
    MIN,
    MOV,
    MUL,
    POW,
    RCC,
    RCP,
    RSQ,
    SGE,
    SLT,
    SUB,
    SWZ,
    XPD,
};
const char* opcodeName(VpOpcode op);

// Output registers, in NV_vertex_program order.
enum VpOutput : uint8_t {
    kOutHPOS,
    kOutCOL0,
    kOutCOL1,
    kOutBFC0,
    kOutBFC1,
    kOutFOGC,
    kOutPSIZ,
    kOutTEX0,
    kOutTEX1,
    kOutTEX2,
    kOutTEX3,
    kOutTEX4,
    kOutTEX5,
    kOutTEX6,
    kOutTEX7,
};
const char* outputName(int out);     // "HPOS", "COL0", ..., "TEX7"
const char* arbOutputName(int out);  // "result.position", "result.color", ...
// Attribute aliases of NV_vertex_program (OPOS=0 WGHT=1 NRML=2 COL0=3 COL1=4 FOGC=5 TEX0..7=8..15).
const char* attribName(int attrib);

enum class VpFile : uint8_t { None, Temp, Attrib, Param, ParamRel, Output, Address };

// Source component selector: x, y, z, w, or the constants 0 and 1 (SWZ only).
enum VpSel : uint8_t { kSelX, kSelY, kSelZ, kSelW, kSelZero, kSelOne };

struct VpSrc {
    VpFile file = VpFile::None;
    uint16_t index = 0;      // register / parameter slot; ParamRel: first slot of the array
    int16_t offset = 0;      // ParamRel: constant offset added to A0.x
    uint16_t arraySize = 0;  // ParamRel: reads with A0.x + offset outside [0, size) give 0
    uint8_t swizzle[4] = {kSelX, kSelY, kSelZ, kSelW};
    uint8_t negate = 0;  // bit i: negate component i
};

struct VpDst {
    VpFile file = VpFile::None;
    uint16_t index = 0;
    uint8_t mask = 0xF;  // bit 0 = x ... bit 3 = w
};

struct VpInstruction {
    VpOpcode op = VpOpcode::MOV;
    uint8_t srcCount = 0;
    VpDst dst;
    VpSrc src[3];
};

// ARB parameter bindings (NV programs read c[] directly).
enum class VpMatrix : uint8_t { None, Modelview, Projection, Mvp, Texture, Program };
enum class VpMatrixTransform : uint8_t { Identity, Inverse, Transpose, InverseTranspose };

struct VpParamBinding {
    enum class Kind : uint8_t { Constant, Env, Local, MatrixRow, StateVector };
    Kind kind = Kind::Constant;
    std::array<double, 4> value{};  // Constant
    uint16_t index = 0;             // Env/Local index, matrix unit (texture/program)
    VpMatrix matrix = VpMatrix::None;
    VpMatrixTransform transform = VpMatrixTransform::Identity;
    uint8_t row = 0;
    std::string stateKey;  // StateVector: canonical name, e.g. "state.light[0].diffuse"
};

// The decoded program: compact, independent of the source text.
struct DecodedVertexProgram {
    VpLanguage language = VpLanguage::NV10;
    bool positionInvariant = false;
    std::vector<VpInstruction> code;
    uint16_t attribsRead = 0;              // bit a: v[a] read
    uint16_t outputsWritten = 0;           // bit o: o[o] written (or computed: HPOS if invariant)
    std::bitset<kVpParams> paramsWritten;  // VSP1.0: c[] registers written
    int tempsUsed = 0;
    std::vector<VpParamBinding> params;  // ARB: slot i's binding (size <= 96)
    bool isArb() const { return language == VpLanguage::ARB10; }
    bool isStateProgram() const { return language == VpLanguage::NVState10; }
};

// Assembles NV (!!VP1.0, !!VP1.1, !!VSP1.0) or ARB (!!ARBvp1.0) source; the header picks the
// language.  Throws ProgramError (front/program_lexer.h) with line, column and the offending
// token for every load-time rule.  Defined in front/vp_assembler.cpp.
DecodedVertexProgram assembleVertexProgram(std::string_view source,
                                           const std::string& fileName = "<program>");

// Text form of a decoded program.  NV programs disassemble to source that assembles back to
// the same decoded program; ARB programs list their parameter slots as `# slot N: binding`
// comments and refer to them as p[N] (a listing, not meant to be reassembled).
std::string disassemble(const DecodedVertexProgram& program);

// ---- Device-side state a program reads ------------------------------------------------

using VpVec4 = std::array<double, 4>;
using VpMat4 = std::array<std::array<double, 4>, 4>;  // row-major: m[row][col]
VpMat4 identityMat4();
VpMat4 multiply(const VpMat4& a, const VpMat4& b);
VpMat4 transpose(const VpMat4& m);
VpMat4 inverse(const VpMat4& m);  // Gauss–Jordan with partial pivoting; singular → zeros

// Matrix stacks' current tops, as the fixed-function pipeline sees them.
struct VpMatrixState {
    VpMat4 modelview = identityMat4();
    VpMat4 projection = identityMat4();
    std::array<VpMat4, kVpTextureUnits> texture{identityMat4(), identityMat4(), identityMat4(),
                                                identityMat4(), identityMat4(), identityMat4(),
                                                identityMat4(), identityMat4()};
    std::array<VpMat4, kVpProgramMatrices> program{identityMat4(), identityMat4(), identityMat4(),
                                                   identityMat4(), identityMat4(), identityMat4(),
                                                   identityMat4(), identityMat4()};
    VpMat4 mvp() const { return multiply(projection, modelview); }  // MVP = P·M
    VpMat4 get(VpMatrix which, int unit, VpMatrixTransform tf) const;
};

// Program parameters shared by all vertex programs: NV c[0..95] (ProgramParameter4*NV,
// TrackMatrixNV) which are also ARB program.env[0..95] (NV/ARB interaction).
class VpParameterState {
  public:
    VpParameterState();
    void set(int index, const VpVec4& v);  // throws InputError if index outside 0..95
    const VpVec4& get(int index) const { return c_[static_cast<size_t>(index)]; }
    const std::array<VpVec4, kVpParams>& all() const { return c_; }
    // TrackMatrixNV(VERTEX_PROGRAM_NV, address, matrix, transform): address % 4 == 0.
    // matrix None stops tracking.  `unit` selects TEXTUREi / MATRIXi_NV.
    void trackMatrix(int address, VpMatrix matrix, int unit = 0,
                     VpMatrixTransform transform = VpMatrixTransform::Identity);
    // Loads every tracked matrix row-wise into its four registers (call when the matrices
    // change, before a draw).
    void updateTracked(const VpMatrixState& matrices);
    // Results written by a vertex state program.
    void applyStateProgramResult(const std::bitset<kVpParams>& written,
                                 const std::array<VpVec4, kVpParams>& values);

  private:
    struct Track {
        VpMatrix matrix = VpMatrix::None;
        int unit = 0;
        VpMatrixTransform transform = VpMatrixTransform::Identity;
    };
    std::array<VpVec4, kVpParams> c_{};
    std::array<Track, kVpTrackedBlocks> track_{};
};

// Other GL state an ARB program can bind (state.material.*, state.light[n].*, state.fog.*,
// ...), by canonical name.  A binding the device did not supply fails at draw with
// UnsupportedError naming it.
using VpStateVectors = std::map<std::string, VpVec4>;

// ---- The program object and batch execution ---------------------------------------------

class VertexProgram {
  public:
    explicit VertexProgram(DecodedVertexProgram decoded);
    static VertexProgram assemble(std::string_view source,
                                  const std::string& fileName = "<program>") {
        return VertexProgram(assembleVertexProgram(source, fileName));
    }
    const DecodedVertexProgram& decoded() const { return *decoded_; }
    // ARB program.local[i] (ProgramLocalParameter4*ARB).
    void setLocal(int index, const VpVec4& v);
    const std::array<VpVec4, kVpParams>& locals() const { return locals_; }

  private:
    std::shared_ptr<const DecodedVertexProgram> decoded_;
    std::array<VpVec4, kVpParams> locals_{};
};

// Everything a draw binds: resolved parameter table and arithmetic, ready to run batches.
// Build one per draw (or when parameters change); runBatch is const and thread safe.
class VpRoutine {
  public:
    VpRoutine(const VertexProgram& program, const VpParameterState& params,
              const VpMatrixState& matrices, const VertexKnobs& knobs,
              const VpStateVectors& stateVectors = {});
    const DecodedVertexProgram& decoded() const { return *decoded_; }
    VpArith arith() const { return arith_; }
    const std::array<VpVec4, kVpParams>& paramTable() const { return table_; }
    const VpMat4& mvp() const { return mvp_; }  // P·M of the bound matrices

    // SoA batch.  attrib[a][c] points at `count` values of component c of v[a]; a null
    // pointer means "use current[a][c]" for every vertex (the GL current attribute).
    struct Input {
        size_t count = 0;
        std::array<std::array<const double*, 4>, kVpAttribs> attrib{};
        std::array<VpVec4, kVpAttribs> current{};
    };
    // out[o][c] receives `count` values of o[o].c; null pointers are skipped.
    struct Output {
        std::array<std::array<double*, 4>, kVpOutputs> out{};
    };
    // Runs the program on every vertex.  Values are converted to the ALU's format on input
    // (binary32: round to nearest, exact for binary32 data) and widened exactly on output.
    // Results are identical for any thread count.
    void runBatch(const Input& in, const Output& out, bool parallel = true) const;

    // One vertex; returns all 15 outputs (unwritten ones are (0,0,0,1)).
    std::array<VpVec4, kVpOutputs> runOne(const std::array<VpVec4, kVpAttribs>& attribs) const;

    // VSP1.0 state program: runs once with v[0] = `v0`; returns the c[] table afterwards
    // (written registers are decoded().paramsWritten).
    std::array<VpVec4, kVpParams> runStateProgram(const VpVec4& v0) const;

  private:
    std::shared_ptr<const DecodedVertexProgram> decoded_;
    VpArith arith_;
    VertexKnobs knobs_;
    std::array<VpVec4, kVpParams> table_{};
    VpMat4 mvp_{};  // position-invariant programs: HPOS = MVP · v[OPOS] in the program's ALU
};

// The Device's vertex stage for a bound program (stages.h): wraps one VpRoutine.
// Usage: device.setVertexStage(std::make_shared<VertexProgramStage>(VpRoutine(prog, params,
// matrices, device.profile().vp, stateVectors), device.profile().ff.transform));
// HPOS, colours, FOGC, PSIZ and TEX0..7 come from the program.  Position-invariant programs
// (NV_position_invariant / ARB_position_invariant) take HPOS from the device's fixed-function
// transform (FixedFunctionVertexStage with MVP = P·M of `matrices` and `ffTransform`), so
// they match fixed-function passes bit for bit, as the options promise.
class VertexProgramStage final : public VertexStage {
  public:
    explicit VertexProgramStage(VpRoutine routine, Precision ffTransform = Precision::Binary32,
                                bool parallel = false);
    ~VertexProgramStage() override;
    const char* name() const override;
    uint16_t outputsWritten() const override { return routine_.decoded().outputsWritten; }
    void run(const VertexStageInput& in, const VertexStageOutput& out) const override;
    const VpRoutine& routine() const { return routine_; }

  private:
    VpRoutine routine_;
    std::unique_ptr<VertexStage> fixedPosition_;  // position-invariant programs only
    bool parallel_;  // false: the device already runs batches from several threads
};

}  // namespace tetrast::pipeline
