// Pre-integration tables (Röttger, Kraus & Ertl 2000; Kraus, Qiao & Ebert 2004 §3, eq. 1;
// convexification paper §8): the segment integral of docs/algorithms.md §1 for a ray segment whose
// scalar runs linearly from s_front to s_back over a length l, tabulated over
// (s_front, s_back, l) — or over (s_front, s_back) for models that need no length axis.
//
// Built by our own integrator (independent of reference/): the optical depth is integrated
// in closed form on each piece between transfer-function control points (extinction is
// linear there, so the depth is quadratic), the colour integral ∫ c·tau·e^{-D} dt by
// adaptive Gauss–Kronrod (7/15) to an absolute tolerance. The tables hold binary64 values;
// texture storage (RGBA8, HILO16, float) is the quantisation step applied at upload.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/lru_cache.h"
#include "core/optical_model.h"
#include "core/transfer_function.h"

namespace tetrast::tetra {

// How the length axis is sampled (texel k sits at lengthAt(k)).
enum class LengthAxis {
    Uniform,  // l_k = l_max · k/(n−1)
    Log,   // Kraus et al. eq. 1: l = 0, Δl, 2Δl, 4Δl, …, l_max with Δl = 2^−(n−2)·l_max
    Exp2,  // convexification §8: l' = 1 − 2^−l sampled uniformly over [0, 1 − 2^−l_max]
};
enum class TableStorage { Rgba8, Hilo16, Float };      // texture format at upload
enum class TableQuantity { Opacity, OpticalDensity };  // what the alpha channel holds
enum class TableBuild { Full, Incremental };

LengthAxis parseLengthAxis(std::string_view s);      // uniform | log | exp2 (InputError otherwise)
TableStorage parseTableStorage(std::string_view s);  // rgba8 | hilo16 | float
TableBuild parseTableBuild(std::string_view s);      // full | incremental

struct TableLayout {
    int nFront = 256, nBack = 256, nLength = 16;  // nLength ignored by 2D tables
    double sMin = 0.0, sMax = 1.0;                // scalar range of the s axes
    double lMax = 1.0;                            // longest segment (e.g. longest tet edge)
    LengthAxis axis = LengthAxis::Uniform;
    TableStorage storage = TableStorage::Rgba8;
    TableQuantity quantity = TableQuantity::Opacity;

    double sAt(int i, int n) const;  // scalar at texel i of an s axis with n texels
    double lengthAt(int k) const;    // length at texel k of the length axis
    // Texture coordinates that hit texel centres: s = sMin → 1/(2n), s = sMax → 1 − 1/(2n);
    // lengthCoord follows the axis mapping (for Log exactly Kraus et al. eq. 1).
    double sCoord(double s, int n) const;
    double lengthCoord(double l) const;
    // Continuous texel index of a length (inverse of lengthAt, for interpolation).
    double lengthIndex(double l) const;
};

struct PreintTable {
    OpticalModel model = OpticalModel::EmissionAbsorption;
    TableLayout layout;
    bool is3D = true;
    // RGBA per texel, index ((k·nBack + j)·nFront + i)·4 for (s_front_i, s_back_j, l_k).
    std::vector<double> rgba;
    // Values stored in fixed-point textures are value/scale (scale[c] >= max of channel c,
    // 1 where the channel already lies in [0, 1]); shaders multiply back.
    std::array<double, 4> scale{1, 1, 1, 1};
    double tolerance = 0.0;  // absolute tolerance the texels were integrated to (Full)

    std::array<double, 4> at(int i, int j, int k = 0) const;
    // Trilinear (bilinear for 2D) interpolation in texel space at scalar/length values,
    // clamped to the table range: what a LINEAR texture fetch without quantisation returns.
    std::array<double, 4> sample(double sFront, double sBack, double length = 0.0) const;
};

struct TableOptions {
    TableBuild build = TableBuild::Full;
    double tolerance = 1e-7;  // absolute, per colour channel, Full build
};

// emission_absorption: RGB = ∫ c·tau·e^{−D(t)} dt (premultiplied), A = opacity 1 − e^{−D(l)}
// or the optical depth D(l). absorption: the same table's alpha (RGB zero).
// Incremental: length slice k from slice k−1 and slice 1 by front-to-back compositing of
// bilinearly interpolated entries (uniform axis only), as later papers sped tables up; its
// accumulated error is what `compareTables` measures.
PreintTable buildTable3D(const TransferFunction& tf, OpticalModel model, const TableLayout& layout,
                         const TableOptions& opt = {});

// emission: RGB = mean of c·tau over [s_f, s_b] (the combiners/program multiply by l),
// A = mean of tau. mip: per channel max over [s_f, s_b] of (r, g, b, 1 − e^{−tau·u}).
PreintTable buildTable2D(const TransferFunction& tf, OpticalModel model, const TableLayout& layout,
                         double mipUnitLength = 1.0);

// Tables kept across renders (tetra::RenderContext owns one cache), keyed by the exact bytes of
// every input (TF points, model, layout, options): the same request returns the same table
// object, and no hash collision can return another's.
using TableCache = LruCache<std::string, PreintTable>;
std::shared_ptr<const PreintTable> cachedTable(TableCache& cache, const TransferFunction& tf,
                                               const OpticalParams& optics,
                                               const TableLayout& layout,
                                               const TableOptions& opt = {});

// Largest absolute per-channel difference between two tables of the same layout.
double maxTableDifference(const PreintTable& a, const PreintTable& b);

// The segment integral at one (s_f, s_b, l) by the table builder's integrator (exposed for
// tests and for the CPU-side PT variants): RGB premultiplied colour, A opacity.
std::array<double, 4> integrateSegment(const TransferFunction& tf, double sFront, double sBack,
                                       double length, double tolerance = 1e-9);

}  // namespace tetrast::tetra
