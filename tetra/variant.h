// Algorithm variants (docs/algorithms.md): `variant.algorithm` + `variant.method` and the
// method's knobs, validated against a registry so that unknown algorithms, methods, knobs
// or values are errors that list what is allowed (`tetrast render --list` prints it).
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace tetrast::tetra {

struct VariantKnobInfo {
    std::string name;
    std::vector<std::string> values;  // allowed values; empty: a number in [lo, hi]
    std::string defaultValue;
    std::string help;
    double lo = 0, hi = 0;  // numeric knobs
};

struct MethodInfo {
    std::string algorithm;
    std::string method;
    std::string help;
    std::vector<VariantKnobInfo> knobs;  // every knob of this method (common ones included)
};

const std::vector<MethodInfo>& listVariants();
// The registry as text: one block per algorithm/method with each knob's values and default.
std::string variantHelp();

class Variant {
  public:
    // The default variant (pt/preint).
    Variant();
    // algorithm/method from the object (defaults: pt, preint), other keys as knobs. Throws
    // InputError naming the key and listing what is allowed.
    // `locate(key, message)` (optional) turns an error about one key into a located error
    // (the scene loader passes FILE:LINE of that key).
    using Locator = std::function<InputError(const std::string& key, const std::string& message)>;
    static Variant fromJson(const nlohmann::json& obj, const Locator& locate = {});
    static Variant make(std::string_view algorithm, std::string_view method);

    // Sets a knob ("algorithm" and "method" included: switching method starts from the new
    // method's defaults and keeps the knobs set explicitly so far that it also has).
    // Validates against the registry.
    void set(std::string_view name, std::string_view value);
    // "k=v" (the CLI's --variant argument).
    void setAssignment(std::string_view assignment);

    const std::string& algorithm() const { return info_->algorithm; }
    const std::string& method() const { return info_->method; }
    const MethodInfo& info() const { return *info_; }
    const std::string& get(std::string_view knob) const;  // TETRAST_CHECK: knob exists
    double getNumber(std::string_view knob) const;
    int getInt(std::string_view knob) const;
    const std::map<std::string, std::string, std::less<>>& values() const { return values_; }
    nlohmann::json toJson() const;

  private:
    explicit Variant(const MethodInfo* info);
    const MethodInfo* info_;
    std::map<std::string, std::string, std::less<>> values_;
    std::set<std::string, std::less<>> explicit_;  // knobs given by set(), not defaults
};

}  // namespace tetrast::tetra
