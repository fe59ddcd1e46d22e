// Validation helpers shared by the scene and experiment loaders (scene.cpp, experiment.cpp):
// a value of a parsed document with its JSON pointer and dotted key (Val), an object whose
// leftover keys are reported as unknown with a did-you-mean (Obj), and the file/line map
// every error is located with (Ctx). Internal to apps/scene.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "apps/scene/data_root.h"
#include "apps/scene/json_lines.h"
#include "core/error.h"

namespace tetrast::scene::detail {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------
// Validation helpers

inline size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min(
                {prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

inline std::string joinNames(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& n : v) s += (s.empty() ? "" : ", ") + n;
    return s;
}

inline std::string describe(const json& j) {
    std::string kind;
    switch (j.type()) {
        case json::value_t::null:
            return "null";
        case json::value_t::boolean:
            kind = "boolean";
            break;
        case json::value_t::number_integer:
        case json::value_t::number_unsigned:
        case json::value_t::number_float:
            kind = "number";
            break;
        case json::value_t::string:
            kind = "string";
            break;
        case json::value_t::array:
            return fmt::format("an array of {}", j.size());
        case json::value_t::object:
            return "an object";
        default:
            return "a value";
    }
    std::string v = j.dump();
    if (v.size() > 40) v = v.substr(0, 37) + "...";
    return kind + " " + v;
}

// Where errors point: the file name and the line of every JSON pointer.
class Ctx {
  public:
    // `rootName` names the top-level object in "unknown key in ..." messages.
    Ctx(std::string file, const std::map<std::string, int64_t>* lines,
        std::string rootName = "the scene")
        : file_(std::move(file)), lines_(lines), rootName_(std::move(rootName)) {}
    const std::string& rootName() const { return rootName_; }

    FileLoc loc(const std::string& ptr) const {
        if (!lines_) return FileLoc(file_);
        std::string p = ptr;
        while (true) {
            if (auto it = lines_->find(p); it != lines_->end())
                return FileLoc::at(file_, it->second);
            if (p.empty()) return FileLoc(file_);
            const size_t slash = p.rfind('/');
            p = slash == std::string::npos ? std::string{} : p.substr(0, slash);
        }
    }
    [[noreturn]] void fail(const std::string& ptr, const std::string& key,
                           const std::string& msg) const {
        throw InputError(loc(ptr), key.empty() ? msg : fmt::format("key '{}': {}", key, msg));
    }

  private:
    std::string file_;
    const std::map<std::string, int64_t>* lines_;
    std::string rootName_;
};

class Obj;

// A value of the document with its pointer and dotted key name (for messages).
class Val {
  public:
    Val(const Ctx& c, const json& j, std::string ptr, std::string key)
        : c_(&c), j_(&j), ptr_(std::move(ptr)), key_(std::move(key)) {}

    const json& raw() const { return *j_; }
    const std::string& ptr() const { return ptr_; }
    const std::string& key() const { return key_; }
    const Ctx& ctx() const { return *c_; }
    [[noreturn]] void fail(const std::string& msg) const { c_->fail(ptr_, key_, msg); }
    [[noreturn]] void expected(const std::string& what) const {
        fail(fmt::format("expected {}, got {}", what, describe(*j_)));
    }

    bool isString() const { return j_->is_string(); }
    bool isObject() const { return j_->is_object(); }
    bool isArray() const { return j_->is_array(); }
    bool isNumber() const { return j_->is_number(); }

    // Every scene number ends up in binary32 arithmetic somewhere downstream (camera,
    // transfer function tables, the emulated pipeline): it must be 0 or have a magnitude in
    // [kMinSceneMagnitude, kMaxSceneMagnitude], so no product or reciprocal of a few of them
    // overflows, underflows to 0 or becomes NaN there.
    static constexpr double kMinSceneMagnitude = 1e-30, kMaxSceneMagnitude = 1e30;
    double number() const {
        if (!j_->is_number()) expected("a number");
        const double v = j_->get<double>();
        if (!std::isfinite(v)) expected("a finite number");
        if (std::abs(v) > kMaxSceneMagnitude || (v != 0.0 && std::abs(v) < kMinSceneMagnitude))
            fail(
                fmt::format("{} is out of range, expected 0 or a magnitude in [{:g}, {:g}] (the "
                            "renderers compute in binary32)",
                            j_->dump(), kMinSceneMagnitude, kMaxSceneMagnitude));
        return v;
    }
    double positive() const {
        const double v = number();
        if (!(v > 0.0)) fail(fmt::format("expected a number > 0, got {}", j_->dump()));
        return v;
    }
    double nonNegative() const {
        const double v = number();
        if (!(v >= 0.0)) fail(fmt::format("expected a number >= 0, got {}", j_->dump()));
        return v;
    }
    double numberIn(double lo, double hi) const {
        const double v = number();
        if (!(v >= lo && v <= hi))
            fail(fmt::format("expected a number in [{}, {}], got {}", lo, hi, j_->dump()));
        return v;
    }
    int64_t integer(int64_t lo, int64_t hi) const {
        if (!j_->is_number_integer()) expected("an integer");
        if (j_->is_number_unsigned() && j_->get<uint64_t>() > static_cast<uint64_t>(hi))
            fail(fmt::format("expected an integer in [{}, {}], got {}", lo, hi, j_->dump()));
        const int64_t v = j_->get<int64_t>();
        if (v < lo || v > hi)
            fail(fmt::format("expected an integer in [{}, {}], got {}", lo, hi, v));
        return v;
    }
    int integer32(int lo, int hi) const { return static_cast<int>(integer(lo, hi)); }
    std::string str() const {
        if (!j_->is_string()) expected("a string");
        return j_->get<std::string>();
    }
    std::string nonEmptyStr() const {
        std::string s = str();
        if (s.empty()) fail("expected a non-empty string");
        return s;
    }
    bool boolean() const {
        if (!j_->is_boolean()) expected("true or false");
        return j_->get<bool>();
    }
    size_t arraySize(size_t minN, size_t maxN, const std::string& what) const {
        if (!j_->is_array() || j_->size() < minN || j_->size() > maxN) expected(what);
        return j_->size();
    }
    Val at(size_t i) const {
        return Val(*c_, (*j_)[i], ptr_ + "/" + std::to_string(i), fmt::format("{}[{}]", key_, i));
    }
    std::vector<double> numbers(size_t n) const {
        arraySize(n, n, fmt::format("an array of {} numbers", n));
        std::vector<double> out;
        for (size_t i = 0; i < n; ++i) out.push_back(at(i).number());
        return out;
    }
    glm::dvec3 vec3() const {
        const auto v = numbers(3);
        return {v[0], v[1], v[2]};
    }
    glm::dvec3 direction() const {
        const glm::dvec3 v = vec3();
        const double l = glm::length(v);
        if (!(l > 0.0) || !std::isfinite(l)) fail("expected a non-zero direction vector");
        return v / l;
    }
    // A path of the scene: "data:REL" is REL under the data root (data_root.h) and must
    // exist; any other relative path is relative to `baseDir` (the scene file's folder).
    std::string path(const fs::path& baseDir) const {
        const std::string s = nonEmptyStr();
        if (s.starts_with(kDataPrefix)) return dataPath(s.substr(kDataPrefix.size()));
        fs::path p(s);
        // Absolute, so that the kept mesh object means the same from any working directory.
        if (p.is_relative()) p = fs::absolute(baseDir / p);
        return p.lexically_normal().string();
    }
    std::string dataPath(const std::string& rel) const {
        if (rel.empty() || fs::path(rel).is_absolute())
            fail(fmt::format("expected a path relative to the data root after '{}', got '{}'",
                             kDataPrefix, rel));
        const DataRoot root = dataRoot();
        const fs::path p = fs::absolute(root.dir / rel).lexically_normal();
        if (!fs::exists(p))
            fail(fmt::format("data file '{}' not found in the data root {} ({})", rel,
                             root.dir.string(), root.origin));
        return p.string();
    }
    Obj object() const;

  private:
    const Ctx* c_;
    const json* j_;
    std::string ptr_;
    std::string key_;
};

// An object being validated: every key read (or asked about) is accepted; leftover keys
// are reported by finish() — as inapplicable if known in another context, else unknown
// with a did-you-mean suggestion.
class Obj {
  public:
    explicit Obj(Val v) : v_(std::move(v)) {
        if (!v_.raw().is_object()) v_.expected("an object");
    }
    const Val& val() const { return v_; }

    bool has(const std::string& k) {
        accepted_.insert(k);
        return v_.raw().contains(k);
    }
    std::optional<Val> get(const std::string& k) {
        if (!has(k)) return std::nullopt;
        return child(k);
    }
    Val req(const std::string& k) {
        if (!has(k))
            v_.ctx().fail(v_.ptr(), v_.key().empty() ? k : v_.key() + "." + k,
                          v_.key().empty() ? "missing required key"
                                           : fmt::format("missing (required in '{}')", v_.key()));
        return child(k);
    }
    Val child(const std::string& k) const {
        return Val(v_.ctx(), v_.raw()[k], v_.ptr() + "/" + jsonPointerToken(k),
                   v_.key().empty() ? k : v_.key() + "." + k);
    }
    [[noreturn]] void failKey(const std::string& k, const std::string& msg) const {
        child(k).fail(msg);
    }
    // Keys that exist in the schema of this object but not in the current context.
    void notApplicable(std::initializer_list<const char*> keys, const std::string& context) {
        for (const char* k : keys)
            if (v_.raw().contains(k) && !accepted_.count(k))
                failKey(k, fmt::format("does not apply to {}", context));
    }
    void finish() const {
        for (const auto& [k, unused] : v_.raw().items()) {
            if (accepted_.count(k)) continue;
            std::string best;
            size_t bestD = 3;
            for (const auto& a : accepted_) {
                const size_t d = editDistance(k, a);
                if (d < bestD) {
                    bestD = d;
                    best = a;
                }
            }
            std::vector<std::string> names(accepted_.begin(), accepted_.end());
            const std::string where = v_.key().empty() ? v_.ctx().rootName() : "'" + v_.key() + "'";
            failKey(k, fmt::format("unknown key in {}{} (expected one of: {})", where,
                                   best.empty() ? "" : " (did you mean '" + best + "'?)",
                                   joinNames(names)));
        }
    }

  private:
    Val v_;
    std::set<std::string> accepted_;
};

inline Obj Val::object() const { return Obj(*this); }

}  // namespace tetrast::scene::detail
