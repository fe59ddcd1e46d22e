// Helpers shared by the fragment-program tests: run a program over many fragments in
// batches of quads (inputs through fragment.texcoord[0..2]), and the register formats'
// rounding written independently of the interpreter (raster/formats.h encoders).
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "pipeline/fragment_program.h"
#include "raster/formats.h"
#include "raster/fp32.h"

namespace tetrast::pipeline::fptest {

using Vec4 = std::array<double, 4>;

inline const FpArith kAllArith[] = {FpArith::Binary32, FpArith::Fp24, FpArith::Binary16,
                                    FpArith::Binary64};

// Round-to-nearest-even into the register format (binary32 and fp24 without denormals).
inline double quantize(FpArith a, double x) {
    switch (a) {
        case FpArith::Binary32:
            return static_cast<double>(raster::flushDenormal(static_cast<float>(x)));
        case FpArith::Fp24:
            return static_cast<double>(raster::decodeFp24(raster::encodeFp24(x)));
        case FpArith::Binary16:
            return static_cast<double>(raster::decodeHalf(raster::encodeHalf(x)));
        case FpArith::Binary64:
            return x;
    }
    return x;
}

// Spacing of the format's values at |x| (for tolerances of approximated functions).
inline double ulp(FpArith a, double x) {
    const int frac = a == FpArith::Binary32   ? 23
                     : a == FpArith::Fp24     ? 16
                     : a == FpArith::Binary16 ? 10
                                              : 52;
    const int minExp = a == FpArith::Binary32   ? -126
                       : a == FpArith::Fp24     ? -62
                       : a == FpArith::Binary16 ? -14
                                                : -1022;
    int e = minExp;
    double ax = x < 0 ? -x : x;
    if (ax >= 1.0) {
        e = 0;
        while (ax >= 2.0 && e < 2000) {
            ax *= 0.5;
            ++e;
        }
    } else if (ax > 0.0) {
        e = 0;
        while (ax < 1.0 && e > minExp) {
            ax *= 2.0;
            --e;
        }
    }
    return raster::scaleF64(1.0, e - frac);
}

inline FragmentKnobs knobs(FpArith a) {
    FragmentKnobs k;
    k.arith = a;
    k.fastest = a;
    return k;
}

// Runs `stage` on fragments whose fragment.texcoord[0..2] are in0/in1/in2 (missing ones 0),
// 64 fragments per run() call; returns result.color per fragment and the kill bits.
struct LaneRun {
    std::vector<Vec4> color;
    std::vector<bool> killed;
    std::vector<double> depth;
};
inline LaneRun runLanes(const FragmentProgramStage& stage, const std::vector<Vec4>& in0,
                        const std::vector<Vec4>& in1 = {}, const std::vector<Vec4>& in2 = {}) {
    LaneRun out;
    const size_t count = in0.size();
    out.color.resize(count);
    out.killed.resize(count);
    out.depth.resize(count);
    TextureAccess<double> tex;
    std::vector<FragmentQuad<double>> quads;
    std::vector<FragmentResult<double>> res;
    for (size_t base = 0; base < count; base += size_t(kQuadBatch) * 4) {
        const size_t n = std::min(count - base, size_t(kQuadBatch) * 4);
        const size_t nq = (n + 3) / 4;
        quads.assign(nq, FragmentQuad<double>{});
        res.assign(nq, FragmentResult<double>{});
        for (size_t i = 0; i < nq * 4; ++i) {
            const size_t f = base + std::min(i, n - 1);  // pad with the last fragment
            FragmentQuad<double>& q = quads[i / 4];
            const size_t k = i % 4;
            q.mask = 0xF;
            for (size_t c = 0; c < 4; ++c) {
                q.pos[c][k] = c == 3 ? 1.0 : 0.5;
                q.v[3][c][k] = in0[f][c];
                q.v[4][c][k] = in1.empty() ? 0.0 : in1[f][c];
                q.v[5][c][k] = in2.empty() ? 0.0 : in2[f][c];
            }
        }
        stage.run(std::span<const FragmentQuad<double>>(quads), tex,
                  std::span<FragmentResult<double>>(res));
        for (size_t i = 0; i < n; ++i) {
            const FragmentResult<double>& r = res[i / 4];
            const size_t k = i % 4;
            out.color[base + i] = {r.color.r[k], r.color.g[k], r.color.b[k], r.color.a[k]};
            out.killed[base + i] = ((r.kill >> k) & 1u) != 0;
            out.depth[base + i] = r.depth[k];
        }
    }
    return out;
}

inline FragmentProgramStage makeStage(const std::string& src, FpArith a,
                                      const FpEnvironment& env = {},
                                      const VpStateVectors& state = {}) {
    FpLimits big{4096, 4096, 4096, 4096, 32, 1024, 12, 512, 512};
    return FragmentProgramStage(FragmentProgram::assemble(src, "test.fp", big), env, knobs(a),
                                VpMatrixState{}, state);
}

// Bitwise equality that treats every NaN as equal to every NaN and +0 ≠ −0.
inline bool sameValue(double a, double b) {
    if (a != a) return b != b;
    return raster::f64Bits(a) == raster::f64Bits(b);
}

}  // namespace tetrast::pipeline::fptest
