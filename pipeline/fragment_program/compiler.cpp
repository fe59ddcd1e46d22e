// The compiled routine of a fragment program (see internal.h): the decoded program decoded
// once more at stage construction into CInstructions (the components each instruction
// reads and writes, constants folded), then into micro-ops (kernels.cpp) with copy
// propagation; what the micro-ops leave out is never written or never read.
#include <algorithm>
#include <iterator>

#include "pipeline/fragment_program/internal.h"

namespace tetrast::pipeline::fprog {

using namespace tetrast::raster;

namespace {

// The compiled shapes' kernels implement fp.mad = separate and fp.frc = below_one; under the
// other choices MAD, the dot products and FRC run `step`.
CShape shapeOf(const DecodedFragmentProgram& d, FpOpcode op) {
    if (((op == FpOpcode::MAD || isDotProduct(op)) && d.mad != FpMad::Separate) ||
        (op == FpOpcode::FRC && d.frc != FpFrc::BelowOne))
        return CShape::Step;
    if (isComponentWise(op)) return CShape::CompWise;
    if (isScalarFunction(op)) return CShape::Scalar;
    if (isDotProduct(op)) return CShape::Dot;
    if (op == FpOpcode::TEX || op == FpOpcode::TXP) return CShape::Tex;
    return CShape::Step;
}

// Source components instruction `ins` of shape `sh` reads from source i when it writes the
// components `mask`.
uint8_t componentsRead(const FpInstruction& ins, CShape sh, int i, uint8_t mask) {
    switch (sh) {
        case CShape::CompWise:
            return mask;
        case CShape::Scalar:
            return 0x1;
        case CShape::Dot:
            if (ins.op == FpOpcode::DP4 || (ins.op == FpOpcode::DPH && i == 1)) return 0xF;
            return 0x7;
        case CShape::Tex:  // (s, t, r) whatever the target, as `texture`; TXP also q
            return ins.op == FpOpcode::TXP ? 0xF : 0x7;
        case CShape::Step:
            break;
    }
    return 0xF;
}

// Per instruction, the components of its destination the compiled routine computes: for a
// temporary written by a compiled shape, those some later instruction reads before they are
// written again (temporaries die at END, so the others never reach an output); all written
// components otherwise.  A backward liveness pass over the straight-line code, with the reads
// of `componentsRead` (a `step` instruction fetches all four swizzled components).
std::vector<uint8_t> liveWriteMasks(const DecodedFragmentProgram& d) {
    std::vector<uint8_t> masks(d.code.size());
    std::vector<uint8_t> live(size_t(d.tempsUsed), 0);
    for (size_t k = d.code.size(); k-- > 0;) {
        const FpInstruction& ins = d.code[k];
        const CShape sh = shapeOf(d, ins.op);
        uint8_t mask = ins.dst.mask;
        if (ins.op != FpOpcode::KIL && ins.dst.file == VpFile::Temp) {
            uint8_t surely = mask;  // XPD keeps w, SCS keeps z and w
            if (ins.op == FpOpcode::XPD) surely &= 0x7;
            if (ins.op == FpOpcode::SCS) surely &= 0x3;
            if (sh != CShape::Step) mask &= live[ins.dst.index];
            live[ins.dst.index] &= uint8_t(~surely);
        }
        masks[k] = mask;
        // An ALU instruction left with nothing to write reads nothing either.
        if (mask == 0 && (sh == CShape::CompWise || sh == CShape::Scalar || sh == CShape::Dot))
            continue;
        for (int i = 0; i < ins.srcCount; ++i) {
            const VpSrc& src = ins.src[i];
            if (src.file != VpFile::Temp) continue;
            const uint8_t need = componentsRead(ins, sh, i, mask);
            for (int c = 0; c < 4; ++c) {
                const uint8_t sel = src.swizzle[c];
                if ((need >> c & 1) && sel != kSelZero && sel != kSelOne)
                    live[src.index] |= uint8_t(1u << sel);
            }
        }
    }
    return masks;
}

inline uint32_t laneRef(uint32_t bank, size_t offset) {
    return (bank << kBankShift) | static_cast<uint32_t>(offset);
}
inline uint32_t registerRef(VpFile file, int index, int comp) {
    const uint32_t bank = file == VpFile::Temp     ? kBankTemp
                          : file == VpFile::Output ? kBankOut
                                                   : kBankAttrib;
    return laneRef(bank, (size_t(index) * 4 + size_t(comp)) * kLanes);
}

// Lane arrays a micro-op may read / writes.  Kernels: their refs (unused source refs are 0,
// an attribute lane, never a temporary or an output).  Fallbacks (Tex, step): every
// component of every register source (step fetches all four), the components written.
bool opReads(const FpCompiledProgram& cp, const MicroOp& m, uint32_t ref) {
    if (m.fn != nullptr)
        return std::find(std::begin(m.src), std::end(m.src), ref) != std::end(m.src);
    const CInstruction& ci = cp.code[m.ins];
    for (int i = 0; i < ci.srcCount; ++i) {
        const COperand& o = ci.src[i];
        if (o.file != VpFile::Temp && o.file != VpFile::Attrib) continue;
        for (int c = 0; c < 4; ++c)
            if (!o.isConst[c] && registerRef(o.file, o.index, o.comp[c]) == ref) return true;
    }
    return false;
}
// `surely`: only the components every run writes (XPD keeps w, SCS keeps z and w).
bool opWrites(const FpCompiledProgram& cp, const MicroOp& m, uint32_t ref, bool surely = false) {
    if (m.fn != nullptr) return m.dst == ref;
    const CInstruction& ci = cp.code[m.ins];
    if (ci.op == FpOpcode::KIL) return false;
    uint8_t mask = ci.mask;
    if (surely && ci.op == FpOpcode::XPD) mask &= 0x7;
    if (surely && ci.op == FpOpcode::SCS) mask &= 0x3;
    const VpFile file = ci.dstTemp ? VpFile::Temp : VpFile::Output;
    for (int c = 0; c < 4; ++c)
        if ((mask >> c & 1) && registerRef(file, ci.dstIndex, c) == ref) return true;
    return false;
}

// Copy propagation over the micro-ops: after a copy D ← S into a temporary (MOV / SWZ
// without _SAT), kernels read S instead of D until either is written again; the copy goes
// when nothing reads D any more (a fallback reads the register file, so one reading D keeps
// it).  A final copy into result.color goes too when nothing writes the component or S
// after it: colorRef points the copy-out at S.  Every value read is the one the copy would
// have made available; only copies are dropped.
void propagateCopies(FpCompiledProgram& cp) {
    std::vector<MicroOp>& ops = cp.ops;
    std::vector<uint8_t> drop(ops.size(), 0);
    for (size_t k = 0; k < ops.size(); ++k) {
        if (ops[k].fn != kCopyOp || (ops[k].dst >> kBankShift) != kBankTemp) continue;
        const uint32_t d = ops[k].dst, s = ops[k].src[0];
        bool stillRead = false;
        for (size_t j = k + 1; j < ops.size(); ++j) {
            MicroOp& m = ops[j];
            if (m.fn != nullptr) {
                for (uint32_t& r : m.src)
                    if (r == d) r = s;  // read before the op's own write
            } else if (opReads(cp, m, d)) {
                stillRead = true;
            }
            if (opWrites(cp, m, d) || opWrites(cp, m, s)) {
                // D's value lives on past here unless this op surely overwrote it.
                if (!opWrites(cp, m, d, true))
                    for (size_t i = j + 1; i < ops.size() && !stillRead; ++i) {
                        if (opReads(cp, ops[i], d)) stillRead = true;
                        if (opWrites(cp, ops[i], d, true)) break;
                    }
                break;
            }
        }
        if (!stillRead) drop[k] = 1;
    }
    for (int c = 0; c < 4; ++c) {
        const uint32_t out = registerRef(VpFile::Output, kFpOutColor, c);
        cp.colorRef[c] = out;
        size_t last = ops.size();
        for (size_t j = 0; j < ops.size(); ++j)
            if (!drop[j] && opWrites(cp, ops[j], out)) last = j;
        if (last == ops.size() || ops[last].fn != kCopyOp) continue;
        const uint32_t s = ops[last].src[0];
        bool overwritten = false;
        for (size_t j = last + 1; j < ops.size(); ++j)
            if (!drop[j] && opWrites(cp, ops[j], s)) overwritten = true;
        if (overwritten) continue;
        cp.colorRef[c] = s;
        drop[last] = 1;
    }
    size_t w = 0;
    for (size_t j = 0; j < ops.size(); ++j)
        if (!drop[j]) ops[w++] = ops[j];
    ops.resize(w);
}

// Runs of equal kernels become groups (a group runs its micro-ops in program order, so any
// run may be grouped, across instructions too).
void groupMicroOps(FpCompiledProgram& cp) {
    for (size_t i = 0; i < cp.ops.size();) {
        size_t j = i + 1;
        if (cp.ops[i].fn != nullptr)
            while (j < cp.ops.size() && cp.ops[j].fn == cp.ops[i].fn && j - i < 255) ++j;
        cp.ops[i].group = static_cast<uint8_t>(j - i);
        i = j;
    }
}

// The CompWise / Scalar / Dot instructions of cp.code as micro-ops; the others as fallbacks.
void buildMicroOps(FpCompiledProgram& cp, FpArith arith) {
    std::vector<uint64_t> constBits;  // slot → bit pattern
    auto constRef = [&](double v) {
        const uint64_t bits = f64Bits(v);
        size_t slot = 0;
        while (slot < constBits.size() && constBits[slot] != bits) ++slot;
        if (slot == constBits.size()) {
            constBits.push_back(bits);
            cp.constLanes.insert(cp.constLanes.end(), kLanes, v);
        }
        return laneRef(kBankConst, slot * kLanes);
    };
    auto auxRef = [&] { return laneRef(kBankAux, size_t(cp.auxSlots++) * kLanes); };
    // Operand component c of o as a lane array: constants from constLanes, negated register
    // components through a negKernel into an auxiliary array (emitted before the
    // instruction's own micro-ops, so it reads the value from before the instruction).
    auto operand = [&](const COperand& o, int c) {
        if (o.isConst[c]) return constRef(o.value[c]);
        const uint32_t ref = registerRef(o.file, o.index, o.comp[c]);
        if (!o.neg[c]) return ref;
        MicroOp m;
        m.fn = kNegOp;
        m.dst = auxRef();
        m.src[0] = ref;
        cp.ops.push_back(m);
        return m.dst;
    };
    for (size_t i = 0; i < cp.code.size(); ++i) {
        const CInstruction& ci = cp.code[i];
        const VpFile dstFile = ci.dstTemp ? VpFile::Temp : VpFile::Output;
        const MicroOp::Fn fn =
            ci.shape == CShape::CompWise || ci.shape == CShape::Scalar || ci.shape == CShape::Dot
                ? kernelFor(arith, ci.op, ci.saturate != 0)
                : nullptr;
        if (fn == nullptr) {
            MicroOp m;
            m.ins = static_cast<uint16_t>(i);
            cp.ops.push_back(m);
            continue;
        }
        if (ci.shape == CShape::CompWise) {
            MicroOp comp[4];
            // A component read after this instruction wrote it: all results go to auxiliary
            // arrays first and are copied at the end (as `step` writes after reading).
            bool deferred = false;
            uint8_t writtenSoFar = 0;
            for (int c = 0; c < 4; ++c) {
                if (((ci.mask >> c) & 1) == 0) continue;
                comp[c].fn = fn;
                for (int s = 0; s < ci.srcCount; ++s) {
                    const COperand& o = ci.src[s];
                    comp[c].src[s] = operand(o, c);
                    if (ci.dstTemp && o.file == VpFile::Temp && o.index == ci.dstIndex &&
                        !o.isConst[c] && !o.neg[c] && ((writtenSoFar >> o.comp[c]) & 1))
                        deferred = true;
                }
                writtenSoFar |= uint8_t(1u << c);
            }
            uint32_t target[4] = {};
            for (int c = 0; c < 4; ++c) {
                if (((ci.mask >> c) & 1) == 0) continue;
                target[c] = registerRef(dstFile, ci.dstIndex, c);
                comp[c].dst = deferred ? auxRef() : target[c];
                cp.ops.push_back(comp[c]);
            }
            if (deferred)
                for (int c = 0; c < 4; ++c) {
                    if (((ci.mask >> c) & 1) == 0) continue;
                    MicroOp m;
                    m.fn = kCopyOp;
                    m.dst = target[c];
                    m.src[0] = comp[c].dst;
                    cp.ops.push_back(m);
                }
            continue;
        }
        // Scalar and Dot: one rounded value into the first written component, copied into
        // the others.  Every lane is read before it is written, so the destination may be a
        // source.
        MicroOp m;
        m.fn = fn;
        if (ci.shape == CShape::Scalar) {
            m.src[0] = operand(ci.src[0], 0);
            if (ci.srcCount > 1) m.src[1] = operand(ci.src[1], 0);
        } else {
            const int nc = ci.op == FpOpcode::DP4 ? 4 : 3;
            for (int c = 0; c < nc; ++c) {
                m.src[c] = operand(ci.src[0], c);
                m.src[4 + c] = operand(ci.src[1], c);
            }
            if (ci.op == FpOpcode::DPH) m.src[7] = operand(ci.src[1], 3);
        }
        int first = -1;
        for (int c = 0; c < 4; ++c) {
            if (((ci.mask >> c) & 1) == 0) continue;
            if (first < 0) {
                first = c;
                m.dst = registerRef(dstFile, ci.dstIndex, c);
                cp.ops.push_back(m);
            } else {
                MicroOp copy;
                copy.fn = kCopyOp;
                copy.dst = registerRef(dstFile, ci.dstIndex, c);
                copy.src[0] = m.dst;
                cp.ops.push_back(copy);
            }
        }
    }
    propagateCopies(cp);
    groupMicroOps(cp);
}

// Marks each TEX/TXP whose successor is a lookup of the same opcode and target on another unit
// with the same source operand, which the first does not overwrite (CInstruction::pairNext).
void markTexturePairs(const DecodedFragmentProgram& d, FpCompiledProgram& cp) {
    for (size_t i = 0; i + 1 < d.code.size(); ++i) {
        const FpInstruction& a = d.code[i];
        const FpInstruction& b = d.code[i + 1];
        if ((a.op != FpOpcode::TEX && a.op != FpOpcode::TXP) || b.op != a.op || a.unit == b.unit ||
            a.target != b.target)
            continue;
        const VpSrc& sa = a.src[0];
        const VpSrc& sb = b.src[0];
        const bool sameSource = sa.file == sb.file && sa.index == sb.index &&
                                sa.offset == sb.offset && sa.arraySize == sb.arraySize &&
                                sa.negate == sb.negate &&
                                std::equal(sa.swizzle, sa.swizzle + 4, sb.swizzle);
        // The first lookup writing (any component of) the register the second reads would
        // change the second's coordinates: no sharing.
        const bool aliases =
            a.dst.file == VpFile::Temp && sb.file == VpFile::Temp && a.dst.index == sb.index;
        if (sameSource && !aliases) cp.code[i].pairNext = 1;
    }
}

}  // namespace

std::shared_ptr<const FpCompiledProgram> compileProgram(const DecodedFragmentProgram& d,
                                                        const std::vector<double>& table,
                                                        FpArith arith) {
    auto cp = std::make_shared<FpCompiledProgram>();
    cp->attribComps.assign(kFpAttribs, 0);
    cp->tempZero.assign(size_t(d.tempsUsed), 0);
    std::vector<uint8_t> written(size_t(d.tempsUsed), 0);
    const std::vector<uint8_t> liveMasks = liveWriteMasks(d);
    for (size_t k = 0; k < d.code.size(); ++k) {
        const FpInstruction& ins = d.code[k];
        CInstruction ci;
        ci.shape = shapeOf(d, ins.op);
        ci.op = ins.op;
        ci.saturate = ins.saturate;
        ci.mask = liveMasks[k];
        ci.dstTemp = ins.dst.file == VpFile::Temp ? 1 : 0;
        ci.dstIndex = ins.dst.index;
        ci.srcCount = ins.srcCount;
        ci.unit = ins.unit;
        ci.target = ins.target;
        for (int i = 0; i < ins.srcCount; ++i) {
            const VpSrc& s = ins.src[i];
            COperand& o = ci.src[i];
            o.file = s.file;
            o.index = s.index;
            const uint8_t need = componentsRead(ins, ci.shape, i, ci.mask);
            for (int c = 0; c < 4; ++c) {
                const uint8_t sel = s.swizzle[c];
                const bool neg = ((s.negate >> c) & 1) != 0;
                o.neg[c] = neg ? 1 : 0;
                if (sel == kSelZero || sel == kSelOne || s.file == VpFile::Param) {
                    const double v = sel == kSelZero  ? 0.0
                                     : sel == kSelOne ? 1.0
                                                      : table[size_t(s.index) * 4 + sel];
                    o.isConst[c] = 1;
                    o.value[c] = neg ? -v : v;
                } else {
                    o.comp[c] = sel;
                    if (s.file == VpFile::Attrib && (need >> c & 1))
                        cp->attribComps[s.index] |= uint8_t(1u << sel);
                }
            }
            if (s.file == VpFile::Attrib && ci.shape == CShape::Step)
                cp->attribComps[s.index] = 0xF;
            if (s.file == VpFile::Temp) {
                // `step` fetches all four swizzled components; the compiled shapes `need`.
                const uint8_t fetched = ci.shape == CShape::Step ? 0xF : need;
                uint8_t comps = 0;
                for (int c = 0; c < 4; ++c)
                    if ((fetched >> c & 1) && !o.isConst[c]) comps |= uint8_t(1u << o.comp[c]);
                cp->tempZero[s.index] |= uint8_t(comps & ~written[s.index]);
            }
        }
        if (ins.op != FpOpcode::KIL) {
            // Components surely written (XPD keeps w, SCS keeps z and w).
            uint8_t m = ins.dst.mask;
            if (ins.op == FpOpcode::XPD) m &= 0x7;
            if (ins.op == FpOpcode::SCS) m &= 0x3;
            if (ci.dstTemp) written[ins.dst.index] |= m;
            if (ins.dst.file == VpFile::Output && ins.dst.index == kFpOutColor)
                cp->colorWritten |= m;
        }
        cp->code.push_back(ci);
    }
    markTexturePairs(d, *cp);
    buildMicroOps(*cp, arith);
    return cp;
}

}  // namespace tetrast::pipeline::fprog
