#include "apps/tetrast/eval_batch.h"

#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "apps/tetrast/commands.h"
#include "core/error.h"

namespace tetrast::cli {

namespace {

using nlohmann::json;

// The options given on the command line, as arguments keyed by option name ("" for the
// positional program), leaving out the batch options themselves.
std::map<std::string, std::vector<std::string>> givenArguments(CLI::App* cmd) {
    std::map<std::string, std::vector<std::string>> given;
    for (const CLI::Option* opt : cmd->get_options()) {
        const std::string name = opt->get_single_name();
        if (opt->count() == 0 || name == "batch" || name == "stop-on-error" || name == "help")
            continue;
        std::vector<std::string>& a = given[opt->get_positional() ? "" : name];
        if (opt->get_expected_min() == 0) {  // a flag
            a.push_back("--" + name);
            continue;
        }
        for (const std::string& r : opt->results()) {
            if (!opt->get_positional()) a.push_back("--" + name);
            a.push_back(r);
        }
    }
    return given;
}

// One JSON value of a case as the argument text of option `key`.
std::string argumentText(const json& v, const std::string& key) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number()) return v.dump();
    throw InputError(
        fmt::format("key '{}': expected a string, a number, true/false or an array "
                    "of strings, got {}",
                    key, v.dump()));
}

// The argument list of one case: the shared arguments with the case's keys replacing theirs.
std::vector<std::string> caseArguments(const std::map<std::string, std::vector<std::string>>& base,
                                       const json& c) {
    if (!c.is_object()) throw InputError("expected a JSON object of options, got " + c.dump());
    std::map<std::string, std::vector<std::string>> args = base;
    std::vector<std::string> extra;
    for (const auto& [key, v] : c.items()) {
        if (key == "args") {
            if (!v.is_array()) throw InputError("key 'args': expected an array of strings");
            for (const json& a : v) extra.push_back(argumentText(a, key));
            continue;
        }
        const std::string name = key == "program" ? "" : key;
        std::vector<std::string>& a = args[name];
        a.clear();
        if (v.is_boolean()) {
            if (v.get<bool>()) a.push_back("--" + key);
            continue;
        }
        for (const json& x : v.is_array() ? v : json::array({v})) {
            if (!name.empty()) a.push_back("--" + key);
            a.push_back(argumentText(x, key));
        }
    }
    std::vector<std::string> out;
    if (auto p = args.find(""); p != args.end()) out = p->second;
    for (const auto& [name, a] : args)
        if (!name.empty()) out.insert(out.end(), a.begin(), a.end());
    out.insert(out.end(), extra.begin(), extra.end());
    return out;
}

// Runs one case as `tetrast eval KIND ARGS --json` in a fresh command parser.
void runCase(const std::string& kind, const std::vector<std::string>& args) {
    CLI::App app;
    addEvalCommands(app);
    std::vector<std::string> argv = {"tetrast", "eval", kind};
    argv.insert(argv.end(), args.begin(), args.end());
    bool hasJson = false;
    for (const std::string& a : args) hasJson = hasJson || a == "--json";
    if (!hasJson) argv.push_back("--json");
    // CLI11 parses a reversed vector of arguments (the program name excluded).
    std::vector<std::string> rev(argv.rbegin(), argv.rend() - 1);
    app.parse(rev);
}

}  // namespace

std::shared_ptr<BatchOptions> addBatchOptions(CLI::App* cmd) {
    auto b = std::make_shared<BatchOptions>();
    cmd->add_option("--batch", b->file,
                    "run many cases in one process: JSON lines of options from FILE ('-': stdin), "
                    "one JSON result per line");
    cmd->add_flag("--stop-on-error", b->stopOnError, "batch: stop at the first case that fails");
    return b;
}

bool runBatchIfRequested(CLI::App* cmd, const std::string& kind, const BatchOptions& b) {
    if (b.file.empty()) return false;
    std::ifstream file;
    if (b.file != "-") {
        file.open(b.file, std::ios::binary);
        if (!file) throw InputError(FileLoc(b.file), "cannot open the batch file");
    }
    std::istream& in = b.file == "-" ? std::cin : file;
    const std::string name = b.file == "-" ? "<stdin>" : b.file;
    const auto base = givenArguments(cmd);
    std::string line;
    int64_t lineNo = 0;
    size_t failed = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank line
        std::string error;
        try {
            runCase(kind, caseArguments(base, json::parse(line)));
        } catch (const CLI::ParseError& e) {
            error = e.what();
        } catch (const InputError& e) {
            // Errors located in another file (the program) keep their place; others get the line.
            error = e.loc().file.empty() ? e.message() : e.what();
        } catch (const json::exception& e) {
            error = fmt::format("not a JSON object: {}", e.what());
        } catch (const std::exception& e) {
            error = e.what();
        }
        if (error.empty()) continue;
        ++failed;
        std::fflush(stdout);
        std::fprintf(stderr, "tetrast: %s:%lld: %s\n", name.c_str(), static_cast<long long>(lineNo),
                     error.c_str());
        std::printf("%s\n", json({{"line", lineNo}, {"error", error}})
                                .dump(-1, ' ', false, json::error_handler_t::replace)
                                .c_str());
        if (b.stopOnError) break;
    }
    std::fflush(stdout);
    if (failed > 0)
        throw Error(fmt::format("{}: {} case{} failed (see the lines above)", name, failed,
                                failed == 1 ? "" : "s"));
    return true;
}

}  // namespace tetrast::cli
