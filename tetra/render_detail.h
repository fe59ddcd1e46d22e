// The algorithms behind tetra::render: one entry point per algorithm family, each running one
// frame (tetra/frame.h) on the emulated device. Not public API: include only from tetra/
// sources and tests.
#pragma once

#include <memory>
#include <string>

#include "core/image.h"
#include "raster/texture.h"
#include "tetra/frame.h"
#include "tetra/render.h"

namespace tetrast::tetra::detail {

// One entry point per algorithm (variant.algorithm); each fills the rest of f.st.
Image renderPt(const Frame& f);     // tetra/pt/pt_render.cpp: pt/classic, pt/stein, pt/preint
Image renderKraus(const Frame& f);  // tetra/pt/kraus_render.cpp: pt/kraus
Image renderVicp(const Frame& f);   // tetra/vicp/vicp_render.cpp: vicp/gf3, vicp/fragment
// tetra/slicing/slicing_render.cpp: slicing/tex3d
Image renderSlicing(const Frame& f);

// InputError unless the profile exposes ARB_fragment_program (fp.available): the algorithms
// that draw with a fragment program (`name`: "pt/kraus", "vicp/fragment") refuse to run on a
// GeForce3 profile rather than emulate a program that GPU could not run.  tetra/render.cpp.
void requireFragmentPrograms(const pipeline::Profile& profile, const char* name);

// The program texts pt/kraus assembles for a variant (kraus.vp / kraus.fp cut by
// selectProgramText), exposed for tests and `tetrast eval`.
struct KrausPrograms {
    std::string vertex, fragment;
};
// `profile` resolves the variant's auto knobs (lut = auto picks the program's lookup form).
KrausPrograms krausPrograms(const Variant& variant, const pipeline::Profile& profile);
// The pseudo-random RGBA8 texture of the dithering (texture unit 2, one texel per pixel,
// repeated; fixed SplitMix64 bytes, made once: constant data, not a cache) and its sampler
// (NEAREST, REPEAT).
inline constexpr int kKrausNoiseSize = 64;
std::shared_ptr<raster::Texture> krausNoiseTexture();
inline raster::SamplerState krausNoiseSampler() {
    raster::SamplerState s;
    s.minFilter = s.magFilter = raster::TexFilter::Nearest;
    return s;
}

}  // namespace tetrast::tetra::detail
