#include "tetra/programs.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>

#include "core/error.h"

namespace tetrast::tetra {

std::string_view programText(std::string_view name) {
    for (const detail::ProgramResource* r = detail::kProgramResources; r->name; ++r)
        if (name == r->name) return r->text;
    std::string known;
    for (const std::string& n : programNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(fmt::format("no GPU program named '{}' is built in (there are: {})", name,
                                 known.empty() ? "none" : known));
}

std::vector<std::string> programNames() {
    std::vector<std::string> names;
    for (const detail::ProgramResource* r = detail::kProgramResources; r->name; ++r)
        names.emplace_back(r->name);
    std::sort(names.begin(), names.end());
    return names;
}

std::string selectProgramText(std::string_view text, std::string_view name,
                              const ProgramChoices& choices) {
    std::string out;
    out.reserve(text.size());
    bool inBlock = false, keep = true;
    size_t blockLine = 0, lineNo = 0;
    auto fail = [&](const std::string& msg) {
        return InputError(fmt::format("{}:{}: {}", name, lineNo, msg));
    };
    for (size_t pos = 0; pos < text.size();) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        const std::string_view line = text.substr(pos, end - pos);
        const bool hasNewline = end < text.size();
        pos = end + 1;
        ++lineNo;
        if (line.starts_with("#if ")) {
            if (inBlock)
                throw fail(
                    fmt::format("nested #if (the block of line {} is still open)", blockLine));
            const std::string_view cond = line.substr(4);
            const size_t eq = cond.find('=');
            if (eq == std::string_view::npos || eq == 0)
                throw fail(fmt::format("'#if {}': expected #if key=value[|value...]", cond));
            const std::string_view key = cond.substr(0, eq);
            const auto it = choices.find(key);
            if (it == choices.end()) {
                std::string known;
                for (const auto& [k, v] : choices) known += (known.empty() ? "" : ", ") + k;
                throw fail(
                    fmt::format("#if on '{}', which is not a choice of this program "
                                "(choices: {})",
                                key, known.empty() ? "none" : known));
            }
            keep = false;
            std::string_view values = cond.substr(eq + 1);
            while (true) {
                const size_t bar = values.find('|');
                if (values.substr(0, bar) == it->second) keep = true;
                if (bar == std::string_view::npos) break;
                values = values.substr(bar + 1);
            }
            inBlock = true;
            blockLine = lineNo;
            if (hasNewline) out += '\n';
            continue;
        }
        if (line.starts_with("#endif")) {
            if (!inBlock) throw fail("#endif without #if");
            inBlock = false;
            keep = true;
            if (hasNewline) out += '\n';
            continue;
        }
        if (keep) out += line;
        if (hasNewline) out += '\n';
    }
    if (inBlock) {
        lineNo = blockLine;
        throw fail("#if without #endif");
    }
    return out;
}

}  // namespace tetrast::tetra
