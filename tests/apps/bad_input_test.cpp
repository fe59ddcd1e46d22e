// Bad input files (tests/data/bad/, listed in cases.txt): each runs through the CLI and must
// end with exit 1 and one located line of our own, within a time bound (no hang, crash or
// unbounded allocation), and no input file may change.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "apps/cli_run.h"
#include "test_data.h"

namespace {

namespace fs = std::filesystem;
using tetrast::test::CliRun;
using tetrast::test::run;

struct BadCase {
    std::string name, args, where, what;
};

// gtest prints the case by its name (the test name says the same).
[[maybe_unused]] void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

fs::path badDir() { return tetrast::test::sourceDir() / "tests" / "data" / "bad"; }

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    size_t b = 0;
    while (b < s.size() && s[b] == ' ') ++b;
    return s.substr(b);
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

std::vector<BadCase> loadCases() {
    std::vector<BadCase> out;
    std::ifstream in(badDir() / "cases.txt");
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> f;
        size_t at = 0;
        for (size_t bar; (bar = line.find(" | ", at)) != std::string::npos; at = bar + 3)
            f.push_back(trim(line.substr(at, bar - at)));
        f.push_back(trim(line.substr(at)));
        if (f.size() != 4) continue;  // BadInput.ManifestParses reports it
        out.push_back({f[0], f[1], f[2], f[3]});
    }
    return out;
}

// Every file under tests/data/bad with its contents' hash: no run may change an input.
std::map<std::string, size_t> hashInputs() {
    std::map<std::string, size_t> h;
    for (const auto& e : fs::recursive_directory_iterator(badDir()))
        if (e.is_regular_file())
            h[e.path().string()] = std::hash<std::string>{}(tetrast::test::slurp(e.path()));
    return h;
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

// Texts of library exceptions that must never reach the user.
const char* const kForeign[] = {"std::",        "bad_alloc",  "vector::",      "type_error",
                                "basic_string", "max_size()", "substr",        "unsupported: /",
                                "read error",   "Not a PNG",  "empty document"};

TEST_P(BadInput, FailsWithOneLocatedLineOfOurs) {
    const BadCase& c = GetParam();
    std::string args = replaceAll(c.args, "{dir}", badDir().string());
    args = replaceAll(args, "{tmp}", tetrast::test::tmpDir().string());
    const auto before = hashInputs();
    const auto t0 = std::chrono::steady_clock::now();
    // The bound is generous for a loaded machine; a hang is stopped by ctest's timeout.
    const CliRun r = run(args);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(seconds, 60.0) << c.name;
    EXPECT_EQ(hashInputs(), before) << "an input file under tests/data/bad changed";
    if (c.where == "-") {
        EXPECT_EQ(r.rc, 0) << r.err;
        EXPECT_NE(r.out.find(c.what), std::string::npos) << r.out;
        return;
    }
    tetrast::test::expectInputError(r, c.where, c.what);
    for (const char* bad : kForeign) EXPECT_EQ(r.err.find(bad), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(Files, BadInput, ::testing::ValuesIn(loadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& i) { return i.param.name; });

TEST(BadInputManifest, EveryLineParsesAndEveryFileIsUsed) {
    std::ifstream in(badDir() / "cases.txt");
    std::string line, all;
    size_t cases = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        ++cases;
        all += line + "\n";
    }
    EXPECT_EQ(cases, loadCases().size()) << "a line of cases.txt does not have 4 fields";
    for (const auto& e : fs::directory_iterator(badDir())) {
        const std::string n = e.path().filename().string();
        if (n == "cases.txt" || e.path().extension() == ".ele") continue;
        // A file is used by a case directly, or through a scene that names it.
        EXPECT_NE(all.find(e.path().stem().string()), std::string::npos)
            << n << " is not used by any case";
    }
}

}  // namespace
