// Batch mode of the `tetrast eval ...` subcommands: many cases in one process. Each line of
// the batch file (or stdin for "-") is one JSON object whose keys are the subcommand's long
// options without the dashes ("attrib": ["v[0]=1,2,3,1"], "profile": "nv40", "json": true)
// plus "program" for the program file and "args" for extra raw arguments. A key replaces
// the option of the same name given on the command line; everything else given there is
// shared by every case. Each case prints its result as one JSON line, in input order; a
// case that fails prints {"line": N, "error": "..."} instead (and the located message on
// stderr), and the batch goes on unless --stop-on-error. Exit 1 if any case failed.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

namespace tetrast::cli {

struct BatchOptions {
    std::string file;  // empty: not a batch
    bool stopOnError = false;
};

// Adds --batch FILE and --stop-on-error to an eval subcommand.
std::shared_ptr<BatchOptions> addBatchOptions(CLI::App* cmd);

// When --batch was given: runs every case of the file through the subcommand `kind`
// ("vp", "fp", "combiners", "texshader") and returns true; false when not a batch.
bool runBatchIfRequested(CLI::App* cmd, const std::string& kind, const BatchOptions& b);

}  // namespace tetrast::cli
