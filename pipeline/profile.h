// Precision profiles of the emulated pipeline (docs/pipeline.md §0): a
// plain struct of knobs aggregating the knob structs of each stage, with the presets gf3,
// nv3x, nv40 and exact. Every knob has a dotted name and can be set from text
// (`--set raster.subpixel_bits=4`); stage code reads knobs, never the profile's name.
//
// Knobs of a stage are added together with that stage, never reserved ahead.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pipeline/knobs.h"
#include "raster/formats.h"
#include "raster/fragment_ops.h"
#include "raster/framebuffer.h"
#include "raster/rasterizer.h"
#include "raster/texture.h"

namespace tetrast::pipeline {

enum class Precision : uint8_t { Binary32, Binary64 };

// Fixed-function vertex path (MVP transform) arithmetic.
struct FixedFunctionKnobs {
    Precision transform = Precision::Binary32;  // ff.transform = binary32 | binary64
};

// Rasterizer and interpolators (docs/pipeline.md §3, §4).
struct RasterKnobs {
    int subpixelBits = 8;                                   // raster.subpixel_bits 1..16
    raster::FillRule fillRule = raster::FillRule::TopLeft;  // raster.fill_rule
    Precision interp = Precision::Binary32;                 // raster.interp
    int colorBits = 8;  // raster.color_bits: COL0/COL1 quantised to k/(2^m−1) after
                        // interpolation; 0 = not quantised
};

// Framebuffer formats (docs/pipeline.md §10.2, §11).
struct FramebufferKnobs {
    raster::ColorFormat color = raster::ColorFormat::RGBA8;    // fb.color
    raster::DepthFormat depth = raster::DepthFormat::Fixed24;  // fb.depth
};

struct Profile {
    std::string name = "gf3";  // informational (reports); never tested by stage code
    VertexKnobs vp;            // vp.*
    FragmentKnobs fp;          // fp.*
    FixedFunctionKnobs ff;     // ff.*
    RasterKnobs raster;        // raster.*
    raster::TextureKnobs tex;  // tex.*
    raster::ColorKnobs color;  // color.*
    raster::BlendKnobs blend;  // blend.*
    FramebufferKnobs fb;       // fb.*
    TextureShaderKnobs ts;     // ts.*
    CombinerKnobs combiner;    // combiner.*

    static Profile gf3();
    static Profile nv3x();
    static Profile nv40();
    static Profile exact();
    // One of the presets by name; InputError listing the valid names otherwise.
    static Profile preset(std::string_view name);
    static std::vector<std::string> presetNames();

    // Sets one knob from text. Unknown names and bad values throw InputError naming the
    // knob, the value and what is accepted. `name` may also be an alias (listKnobs()).
    void setKnob(std::string_view knobName, std::string_view value);
    // Parses "name=value" (the CLI's --set argument) and applies it.
    void setKnobAssignment(std::string_view assignment);
    // Current value of a knob as text (the same spelling setKnob accepts).
    std::string knob(std::string_view knobName) const;
    // (name, value) for every knob, in listKnobs() order — for reports.
    std::vector<std::pair<std::string, std::string>> knobValues() const;
};

struct KnobInfo {
    std::string name;
    std::string values;  // accepted values, e.g. "1..16" or "binary32 | binary64"
    std::string help;
    std::vector<std::string> aliases;
};
const std::vector<KnobInfo>& listKnobs();

// Help text: one line per knob with its accepted values and the preset values.
std::string knobHelp();

}  // namespace tetrast::pipeline
