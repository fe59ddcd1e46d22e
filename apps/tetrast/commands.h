// Subcommands of the `tetrast` CLI. Each unit adds its subcommand(s) to the app; main.cpp
// stays thin.
#pragma once

#include <CLI/CLI.hpp>

namespace tetrast::cli {

void addMeshCommands(CLI::App& app);           // mesh info|convert|generate (cmd_mesh.cpp)
void addReferenceCommands(CLI::App& app);      // reference, compare (cmd_reference.cpp)
void addSortCommands(CLI::App& app);           // sort (cmd_sort.cpp)
void addEvalCommands(CLI::App& app);           // eval vp|fp|combiners (cmd_eval.cpp)
void addRenderCommands(CLI::App& app);         // render (cmd_render.cpp)
void addReportCommands(CLI::App& app);         // report, bench (cmd_report.cpp)
void addEvalTexShaderCommand(CLI::App& eval);  // eval texshader (cmd_eval_texshader.cpp)
void addEvalFpCommand(CLI::App& eval);         // eval fp (cmd_eval_fp.cpp)
void addEvalCombinersCommand(CLI::App& eval);  // eval combiners (cmd_eval_combiners.cpp)

}  // namespace tetrast::cli
