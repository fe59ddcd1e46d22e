// Typed variant knobs: each algorithm's knobs parsed once from the Variant (whose registry,
// tetra/variant.cpp, has already validated every value) into a struct the render code reads
// as enums, numbers and flags — pbrt's Create(ParameterDictionary) pattern — instead of
// comparing knob strings where they are used. `from(variant[, profile])` reads exactly the
// knobs the variant's method has; knobs with an `auto` value resolve against the profile.
#pragma once

#include <string>

#include "raster/framebuffer.h"
#include "tetra/slicing/volume.h"
#include "tetra/tables/preint.h"
#include "tetra/variant.h"
#include "tetra/vicp/vicp_data.h"

namespace tetrast::pipeline {
enum class MinimumTextureLayout : uint8_t;
struct Profile;
}  // namespace tetrast::pipeline

namespace tetrast::tetra {

// Every algorithm: which cells are drawn and in which order (tetra/frame.cpp prepareCells).
struct CellKnobs {
    bool cull = true;           // cull: skip cells whose scalar range the TF maps to nothing
    std::string sort = "auto";  // sort: auto | none | centroid | mpvo | mpvonc | convexify
    static CellKnobs from(const Variant& v);
};

// The pre-integrated table: size and build (pt/preint, pt/kraus, vicp), axis and storage
// (pt/preint, pt/kraus).
struct LutKnobs {
    int size = 256, length = 16;  // lut_size, lut_length
    LengthAxis axis = LengthAxis::Uniform;
    std::string axisName = "uniform";  // lut_scale as given (messages, program selection)
    TableStorage storage = TableStorage::Rgba8;
    TableBuild build = TableBuild::Full;
    // Reads lut_size and lut_length, and each of lut_scale, lut, lut_build the method has.
    // lut = auto is `autoStorage`, or Float where the profile filters textures exactly.
    static LutKnobs from(const Variant& v, const pipeline::Profile& profile,
                         TableStorage autoStorage);
    // tex.weight_bits = 0 and tex.float_linear: the profile's filtering of a float table adds
    // no error (the exact profile).
    static bool exactTextures(const pipeline::Profile& profile);
};

enum class PtMethod { Classic, Stein, Preint };
enum class PtPath { Auto, Combiners, Fixed };

// pt/classic, pt/stein, pt/preint.
struct PtKnobs {
    PtMethod method = PtMethod::Preint;
    PtPath path = PtPath::Fixed;  // classic: always fixed function
    LutKnobs lut;                 // preint
    int expSize = 256;            // stein: exp_size
    // The fragment path the draw takes: combiners, unless fixed was asked for, or auto with a
    // float table (texture shaders have no result type for float textures).
    bool combiners() const;
    static PtKnobs from(const Variant& v, const pipeline::Profile& profile);
};

enum class KrausDither { None, Alpha, Rgb };

// pt/kraus.
struct KrausKnobs {
    LutKnobs lut;
    raster::ColorFormat fb = raster::ColorFormat::RGBA8;
    std::string fbName = "rgba8";
    KrausDither dither = KrausDither::None;
    std::string ditherName = "none";
    std::string interp = "perspective", thickness = "exact";  // program text selection
    static KrausKnobs from(const Variant& v, const pipeline::Profile& profile);
};

enum class VicpMinFormat { Auto, La8, Rgba8 };

// vicp/gf3 and vicp/fragment.
struct VicpKnobs {
    bool gf3 = true;              // method gf3 (else fragment)
    bool debugThickness = false;  // debug=thickness
    VicpLayout layout = VicpLayout::Float;
    LutKnobs lut;  // lut_size, lut_length
    // gf3 only:
    bool edgeFix = true;
    double big = 4;
    int minTex = 128;
    VicpMinFormat minFormat = VicpMinFormat::Auto;
    // The minimum texture's texel layout on a profile with this texture-shader version.
    pipeline::MinimumTextureLayout minimumLayout(int tsVersion) const;
    static VicpKnobs from(const Variant& v);
};

enum class SliceClassify { Post, Pre };

// slicing/tex3d.
struct SlicingKnobs {
    int slices = 0;           // slices (0: from sliceSpacing)
    double sliceSpacing = 0;  // slice_spacing, world units (0: the smallest sample spacing)
    int every = 1;            // slices_every
    SliceClassify classify = SliceClassify::Post;
    bool opacityCorrection = true;                             // opacity_correction
    slicing::VolumeFormat format = slicing::VolumeFormat::L8;  // volume_format
    bool tableFloat = false;                                   // tf_table = rgba32f
    int tableSize = 256;                                       // tf_size
    bool cull = true;
    static SlicingKnobs from(const Variant& v);
};

}  // namespace tetrast::tetra
