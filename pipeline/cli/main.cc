// dltsync: synchronise unsynchronised cameras from digitised marker data by
// the DLT reconstruction residual (Yeadon & King), calibrate their DLTs and
// reconstruct 3D trajectories. See README.md and interface.md.
#include <CLI/CLI.hpp>
#include <iostream>

#include "dltsync/io/interrupt_cleanup.h"
#include "pipeline/cli/commands.h"

namespace dltsync {
std::string g_command_line;

std::vector<std::pair<std::string, std::string>> OptionsUsed(const CLI::App& app) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_name() == "--help" || o->get_name().empty()) continue;
    std::string value;
    for (const std::string& r : o->results()) value += (value.empty() ? "" : " ") + r;
    if (value.empty()) value = o->get_default_str();
    out.emplace_back(o->get_name(), value);
  }
  return out;
}
}  // namespace dltsync

int main(int argc, char** argv) {
  dltsync::InstallInterruptCleanup();
  for (int i = 0; i < argc; ++i) dltsync::g_command_line += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{"dltsync: synchronise cameras to a fraction of a frame by the DLT reconstruction residual"};
  app.set_version_flag("--version", std::string(DLTSYNC_VERSION));
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, dltsync::CommandRunner>> commands;
  const auto add = [&](const char* name, const char* help, dltsync::CommandRunner (*adder)(CLI::App*)) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands.emplace_back(sub, adder(sub));
  };
  add("detect", "find and track AprilTags in a video or photo, with true frame times", dltsync::AddDetectCommand);
  add("calibrate", "DLT coefficients per camera from a calibration object and digitised points",
      dltsync::AddCalibrateCommand);
  add("sync", "time offsets between cameras from digitised markers and their DLTs", dltsync::AddSyncCommand);
  add("reconstruct", "3D trajectories from digitised markers, DLTs and a sync report", dltsync::AddReconstructCommand);
  add("run", "decode, digitise, calibrate, synchronise and reconstruct, in one go", dltsync::AddRunCommand);
  add("check-genlock", "are these cameras genlocked? exit 0 yes, 3 no or cannot tell", dltsync::AddCheckGenlockCommand);
  add("tags", "printable AprilTag sheets at true size (SVG)", dltsync::AddTagsCommand);
  add("import", "digitised data from DLTdv/Argus (xypts) or OpenPose (keypoint JSON)", dltsync::AddImportCommand);
  add("render", "synthetic videos of a scene with known offsets, and their ground truth", dltsync::AddRenderCommand);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const std::exception& e) {
    std::cerr << "dltsync: internal error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
