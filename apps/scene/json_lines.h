// A strict JSON parser (RFC 8259) that remembers where every value came from.
// nlohmann's parser keeps no positions, but scene-file errors must name FILE:LINE, so we
// parse ourselves into nlohmann::json and record, for every JSON pointer, the line and
// column of the value (for object members: of the member's key).
// Strict means: no comments, no trailing commas, no NaN/Infinity, no leading zeros, no
// control characters in strings, valid UTF-8, and duplicate keys are errors.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/error.h"

namespace tetrast::scene {

struct JsonPos {
    int64_t line = 1;    // 1-based
    int64_t column = 1;  // 1-based, in bytes
};

struct JsonDoc {
    nlohmann::json value;
    std::map<std::string, JsonPos> pos;  // JSON pointer ("" = root, "/mesh/n/0") → position

    // The position of `pointer`, or of its nearest recorded ancestor (root: line 1).
    JsonPos find(const std::string& pointer) const;
};

// Parses `text`; a syntax error is an InputError "NAME:LINE: column C: ...". Nesting deeper
// than 512 levels is an error (no unbounded recursion on hostile input).
JsonDoc parseJsonWithPositions(std::string_view text, const std::string& name);

// Escapes one reference token of a JSON pointer (~ → ~0, / → ~1).
std::string jsonPointerToken(std::string_view key);

}  // namespace tetrast::scene
