// tetrast — command-line entry point. Exit codes: 0 ok, 2 usage, 1 anything else; errors
// are printed as `tetrast: FILE:LINE: message`.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/tetrast/commands.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "tetra/mesh/generators.h"

int main(int argc, char** argv) {
    tetrast::tuneAllocator();
    CLI::App app{"tetrast: tetrahedral volume rendering on an emulated GeForce3-era pipeline"};
    app.require_subcommand(1);
    // Global options (--threads, --progress) are accepted after the subcommand too: an option a
    // subcommand does not know falls through to its parents (inherited by every subcommand).
    app.fallthrough(true);
    int threads = 0;
    app.add_option("--threads", threads, "worker threads (default: all cores)")
        ->check(CLI::NonNegativeNumber);
    bool progress = false, noProgress = false;
    app.add_flag("--progress", progress, "always show progress bars on stderr");
    app.add_flag("--no-progress", noProgress,
                 "never show progress bars (default: on a terminal, without --json)");
    std::string maxMemory;
    app.add_option("--max-memory", maxMemory,
                   "memory an input may ask for, e.g. 4G (default: 3/4 of physical RAM)");
    double tetgenSeconds = tetrast::tetra::tetgenTimeLimit();
    app.add_option("--tetgen-seconds", tetgenSeconds, "time budget of one TetGen run")
        ->check(CLI::PositiveNumber);
    app.parse_complete_callback([&] {
        tetrast::setThreadCount(threads);
        try {
            if (!maxMemory.empty())
                tetrast::setMemoryBudget(tetrast::parseByteSize(maxMemory, "--max-memory"));
        } catch (const tetrast::InputError& e) {
            throw tetrast::UsageError(e.what());
        }
        tetrast::tetra::setTetgenTimeLimit(tetgenSeconds);
        if (progress && noProgress)
            throw tetrast::UsageError("--progress and --no-progress exclude each other");
        if (progress) tetrast::setProgressMode(tetrast::ProgressMode::Always);
        if (noProgress) tetrast::setProgressMode(tetrast::ProgressMode::Never);
    });
    tetrast::cli::addMeshCommands(app);
    tetrast::cli::addReferenceCommands(app);
    tetrast::cli::addSortCommands(app);
    tetrast::cli::addEvalCommands(app);
    tetrast::cli::addRenderCommands(app);
    tetrast::cli::addReportCommands(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "tetrast: %s\n", e.what());
        return 2;
    } catch (const tetrast::UsageError& e) {
        std::fprintf(stderr, "tetrast: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "tetrast: %s\n", e.what());
        return 1;
    }
    return 0;
}
