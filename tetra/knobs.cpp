#include "tetra/knobs.h"

#include "pipeline/profile.h"
#include "pipeline/texture_shader.h"

namespace tetrast::tetra {

namespace {

bool has(const Variant& v, std::string_view knob) { return v.values().count(knob) != 0; }

}  // namespace

CellKnobs CellKnobs::from(const Variant& v) {
    CellKnobs k;
    k.cull = v.get("cull") == "on";
    k.sort = v.get("sort");
    return k;
}

bool LutKnobs::exactTextures(const pipeline::Profile& profile) {
    return profile.tex.weightBits == 0 && profile.tex.floatLinear;
}

LutKnobs LutKnobs::from(const Variant& v, const pipeline::Profile& profile,
                        TableStorage autoStorage) {
    LutKnobs k;
    k.size = v.getInt("lut_size");
    k.length = v.getInt("lut_length");
    if (has(v, "lut_scale")) {
        k.axisName = v.get("lut_scale");
        k.axis = parseLengthAxis(k.axisName);
    }
    if (has(v, "lut")) {
        const std::string& s = v.get("lut");
        k.storage = s != "auto"              ? parseTableStorage(s)
                    : exactTextures(profile) ? TableStorage::Float
                                             : autoStorage;
    }
    if (has(v, "lut_build")) k.build = parseTableBuild(v.get("lut_build"));
    return k;
}

bool PtKnobs::combiners() const {
    return path == PtPath::Combiners ||
           (path == PtPath::Auto &&
            !(method == PtMethod::Preint && lut.storage == TableStorage::Float));
}

PtKnobs PtKnobs::from(const Variant& v, const pipeline::Profile& profile) {
    PtKnobs k;
    const std::string& m = v.method();
    k.method = m == "classic" ? PtMethod::Classic
               : m == "stein" ? PtMethod::Stein
                              : PtMethod::Preint;
    if (k.method != PtMethod::Classic) {
        const std::string& p = v.get("path");
        k.path = p == "combiners" ? PtPath::Combiners : p == "fixed" ? PtPath::Fixed : PtPath::Auto;
    }
    if (k.method == PtMethod::Preint) k.lut = LutKnobs::from(v, profile, TableStorage::Rgba8);
    if (k.method == PtMethod::Stein) k.expSize = v.getInt("exp_size");
    return k;
}

KrausKnobs KrausKnobs::from(const Variant& v, const pipeline::Profile& profile) {
    KrausKnobs k;
    k.lut = LutKnobs::from(v, profile, TableStorage::Hilo16);
    k.fbName = v.get("fb");
    k.fb = k.fbName == "rgba8"     ? raster::ColorFormat::RGBA8
           : k.fbName == "rgba16f" ? raster::ColorFormat::RGBA16F
                                   : raster::ColorFormat::RGBA32F;
    k.ditherName = v.get("dither");
    k.dither = k.ditherName == "alpha" ? KrausDither::Alpha
               : k.ditherName == "rgb" ? KrausDither::Rgb
                                       : KrausDither::None;
    k.interp = v.get("interp");
    k.thickness = v.get("thickness");
    return k;
}

pipeline::MinimumTextureLayout VicpKnobs::minimumLayout(int tsVersion) const {
    switch (minFormat) {
        case VicpMinFormat::La8:
            return pipeline::MinimumTextureLayout::La8;
        case VicpMinFormat::Rgba8:
            return pipeline::MinimumTextureLayout::Rgba8BlueOne;
        case VicpMinFormat::Auto:
            break;
    }
    return tsVersion >= 3 ? pipeline::MinimumTextureLayout::La8
                          : pipeline::MinimumTextureLayout::Rgba8BlueOne;
}

VicpKnobs VicpKnobs::from(const Variant& v) {
    VicpKnobs k;
    k.gf3 = v.method() == "gf3";
    k.debugThickness = v.get("debug") == "thickness";
    k.layout = parseVicpLayout(v.get("layout"));
    k.lut.size = v.getInt("lut_size");
    k.lut.length = v.getInt("lut_length");
    if (k.gf3) {
        k.edgeFix = v.get("edge_fix") == "on";
        k.big = v.getNumber("big");
        k.minTex = v.getInt("min_tex");
        const std::string& f = v.get("min_format");
        k.minFormat = f == "la8"     ? VicpMinFormat::La8
                      : f == "rgba8" ? VicpMinFormat::Rgba8
                                     : VicpMinFormat::Auto;
    }
    return k;
}

SlicingKnobs SlicingKnobs::from(const Variant& v) {
    SlicingKnobs k;
    k.slices = v.getInt("slices");
    k.sliceSpacing = v.getNumber("slice_spacing");
    k.every = v.getInt("slices_every");
    k.classify = v.get("classify") == "pre" ? SliceClassify::Pre : SliceClassify::Post;
    k.opacityCorrection = v.get("opacity_correction") == "on";
    const std::string& f = v.get("volume_format");
    k.format = f == "a8"       ? slicing::VolumeFormat::A8
               : f == "hilo16" ? slicing::VolumeFormat::Hilo16
                               : slicing::VolumeFormat::L8;
    k.tableFloat = v.get("tf_table") == "rgba32f";
    k.tableSize = v.getInt("tf_size");
    k.cull = v.get("cull") == "on";
    return k;
}

}  // namespace tetrast::tetra
