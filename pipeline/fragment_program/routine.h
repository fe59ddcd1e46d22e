// Running the compiled routine of a fragment program (compiler.cpp) over one batch: the
// micro-ops through their kernels, TEX / TXP with the coordinates read in place and the
// texels rounded straight into the written components (two lookups sharing their setup when
// raster::hilo16PairApplies), the other opcodes through the interpreter's `step`.
// Included by stage.cpp only, so that the compiler sees the routine's entry and loop in the
// same unit as the pass that calls it once per batch (and inlines them there).
#pragma once

#include <algorithm>
#include <type_traits>

#include "pipeline/fragment_program/internal.h"

namespace tetrast::pipeline::fprog {

template <class Real, FpArith A>
struct CompiledRun {
    const Interpreter<Real, A>& in;  // `step` for the fallbacks
    const TextureAccess<Real>& tex;
    Scratch& r;
    int n;  // lanes in use (4 per quad)

    // Component c of a compiled operand as a lane array: the register's own lanes when it
    // is read as is, else `buf` filled with the constant or the negated lanes.
    const double* view(const COperand& o, int c, double* buf) const {
        if (o.isConst[c]) {
            std::fill_n(buf, n, o.value[c]);
            return buf;
        }
        const double* p = lanePtr(o.file == VpFile::Temp ? r.temp : r.attrib, o.index, o.comp[c]);
        if (!o.neg[c]) return p;
        for (int l = 0; l < n; ++l) buf[l] = -p[l];
        return buf;
    }

    // Where a compiled TEX / TXP writes: the written components' lane arrays, texels rounded
    // into the register format (and saturated under _SAT) as `step` writes them.
    struct TexDst {
        double* d[4] = {nullptr, nullptr, nullptr, nullptr};
        bool sat = false;
        void put(int c, int b, const Real* v) const {
            if (d[c] == nullptr) return;
            loadQuad<Real, A>(v, d[c] + b);  // roundTo<A>
            if (sat)
                for (int k = 0; k < 4; ++k) d[c][b + k] = saturate(d[c][b + k]);
        }
        void putQuad(int b, const raster::QuadColor<Real>& out) const {
            put(0, b, out.r);
            put(1, b, out.g);
            put(2, b, out.b);
            put(3, b, out.a);
        }
    };
    TexDst texDst(const CInstruction& ci) const {
        TexDst t;
        double* dstBase = ci.dstTemp ? r.temp : r.out;
        for (int c = 0; c < 4; ++c)
            if ((ci.mask >> c) & 1) t.d[c] = lanePtr(dstBase, ci.dstIndex, c);
        t.sat = ci.saturate != 0;
        return t;
    }

    // The source operand of a compiled TEX / TXP as lane arrays (x, y, z; w for TXP only).
    struct TexCoordLanes {
        const double* x;
        const double* y;
        const double* z;
        const double* w;
        bool projective;
        // Quad b's coordinates as `texture` forms them (TXP: each divided by q, rounded).
        void quad(int b, raster::QuadCoords<Real>& qc) const {
#if defined(__SSE2__)
            if constexpr (std::is_same_v<Real, float>) {
                if (!projective) {  // static_cast<float> four lanes at a time (cvtpd2ps)
                    auto narrow = [b](const double* p, float* out) {
                        _mm_storeu_ps(out, _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(p + b)),
                                                         _mm_cvtpd_ps(_mm_loadu_pd(p + b + 2))));
                    };
                    narrow(x, qc.s);
                    narrow(y, qc.t);
                    narrow(z, qc.r);
                    return;
                }
            }
#endif
            for (int k = 0; k < 4; ++k) {
                double cx = x[b + k], cy = y[b + k], cz = z[b + k];
                if (projective) {
                    const double q = w[b + k];
                    cx = roundTo<A>(cx / q);
                    cy = roundTo<A>(cy / q);
                    cz = roundTo<A>(cz / q);
                }
                qc.s[k] = static_cast<Real>(cx);
                qc.t[k] = static_cast<Real>(cy);
                qc.r[k] = static_cast<Real>(cz);
            }
        }
    };
    TexCoordLanes texCoords(const CInstruction& ci, double buf[4][kLanes]) const {
        const bool projective = ci.op == FpOpcode::TXP;
        return {view(ci.src[0], 0, buf[0]), view(ci.src[0], 1, buf[1]), view(ci.src[0], 2, buf[2]),
                projective ? view(ci.src[0], 3, buf[3]) : nullptr, projective};
    }

    // TEX / TXP as `texture` and `step` compute them, with the coordinates read in place
    // and the texels rounded straight into the written components, quad by quad (a quad
    // reads only its own lanes, so a destination that is also the source is safe).
    void textureCompiled(const CInstruction& ci, double buf[4][kLanes]) const {
        const auto& unit = tex.units[ci.unit];
        const TexDst dst = texDst(ci);
        if (!unit.texture || unit.texture->target() != ci.target) {
            const Real zero[4] = {0, 0, 0, 0}, one[4] = {1, 1, 1, 1};
            for (int b = 0; b < n; b += 4)
                for (int c = 0; c < 4; ++c) dst.put(c, b, c == 3 ? one : zero);
            return;
        }
        raster::SamplerParams p = unit.params;
        p.consumer = raster::TexConsumer::FragmentProgram;
        const TexCoordLanes co = texCoords(ci, buf);
        for (int b = 0; b < n; b += 4) {
            raster::QuadCoords<Real> qc;
            co.quad(b, qc);
            raster::QuadColor<Real> out;
            raster::sampleQuad<Real>(p, *unit.texture, qc, out, 0xF);
            dst.putQuad(b, out);
        }
    }

    // Two consecutive lookups a, b marked pairNext (same source, same opcode and target,
    // a's destination not b's source) when both units hold complete HILO16 textures that
    // raster::hilo16PairApplies to: the coordinates are formed once per quad and the filter
    // setup is shared (raster::sampleTrilinearHilo16Pair, bit-identical to the two
    // sampleQuad calls textureCompiled makes). a's texels are written before b's, as in
    // program order; b's coordinates are read before either write, which is what b reads
    // unfused too (a does not write them). Returns false (nothing done) otherwise.
    bool texturePairCompiled(const CInstruction& a, const CInstruction& b,
                             double buf[4][kLanes]) const {
        if constexpr (!std::is_same_v<Real, float>) {
            (void)a;
            (void)b;
            (void)buf;
            return false;
        } else {
            const auto& ua = tex.units[a.unit];
            const auto& ub = tex.units[b.unit];
            if (!ua.texture || ua.texture->target() != a.target || !ub.texture ||
                ub.texture->target() != b.target)
                return false;
            raster::SamplerParams pa = ua.params, pb = ub.params;
            pa.consumer = raster::TexConsumer::FragmentProgram;
            pb.consumer = raster::TexConsumer::FragmentProgram;
            if (!raster::hilo16PairApplies(pa, pb)) return false;
            const TexDst da = texDst(a), db = texDst(b);
            const TexCoordLanes co = texCoords(a, buf);
            for (int q = 0; q < n; q += 4) {
                raster::QuadCoords<float> qc;
                co.quad(q, qc);
                raster::QuadColor<float> oa, ob;
                raster::sampleTrilinearHilo16Pair(pa, *ua.texture, pb, *ub.texture, qc, oa, ob);
                da.putQuad(q, oa);
                db.putQuad(q, ob);
            }
            return true;
        }
    }

    uint64_t run(const FpCompiledProgram& cp) const {
        double s[3][4][kLanes];
        double res[4][kLanes];
        uint64_t kill = 0;
        const Banks banks{{r.attrib, r.temp, r.out, nullptr, r.aux},
                          {r.attrib, r.temp, r.out, cp.constLanes.data(), r.aux}};
        for (size_t j = 0; j < cp.ops.size(); ++j) {
            const MicroOp& m = cp.ops[j];
            if (m.fn != nullptr) {
                m.fn(m, banks, n);
                j += m.group - 1u;
                continue;
            }
            const CInstruction& ci = cp.code[m.ins];
            if (ci.shape != CShape::Tex) {
                in.step(in.prog.code[m.ins], s, res, kill);
                continue;
            }
            // A Tex instruction is a single micro-op, so the next one is instruction ins + 1.
            if (ci.pairNext && texturePairCompiled(ci, cp.code[size_t(m.ins) + 1], s[0])) {
                ++j;
                continue;
            }
            textureCompiled(ci, s[0]);
        }
        return kill;
    }
};

template <class Real, FpArith A>
inline uint64_t executeCompiled(const Interpreter<Real, A>& in, const FpCompiledProgram& cp) {
    return CompiledRun<Real, A>{in, in.tex, in.r, in.n}.run(cp);
}

}  // namespace tetrast::pipeline::fprog
