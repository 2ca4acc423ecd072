// The subcommands of the dltsync executable. Each registers its options on
// the CLI11 app and returns the exit status of interface.md: 0 success, 1 the
// input or the work failed (one line on stderr says what and where).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace dltsync {

using CommandRunner = std::function<int()>;

CommandRunner AddCalibrateCommand(CLI::App* app);
CommandRunner AddSyncCommand(CLI::App* app);
CommandRunner AddReconstructCommand(CLI::App* app);
CommandRunner AddRenderCommand(CLI::App* app);
CommandRunner AddDetectCommand(CLI::App* app);
CommandRunner AddRunCommand(CLI::App* app);
CommandRunner AddCheckGenlockCommand(CLI::App* app);
CommandRunner AddTagsCommand(CLI::App* app);
CommandRunner AddImportCommand(CLI::App* app);
CommandRunner AddExportCommand(CLI::App* app);

// The command line as typed, for provenance.
extern std::string g_command_line;

// Every option of a parsed (sub)command with the value it had, defaults
// included: what a report records as "the options used".
std::vector<std::pair<std::string, std::string>> OptionsUsed(const CLI::App& app);

}  // namespace dltsync
