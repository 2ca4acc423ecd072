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
  app.footer(
      "Files and conventions: docs/formats.md. Exit status: 0 success; 1 the input or the work failed (one line on "
      "stderr says why; nothing is left half-written); 2 bad usage; 3 check-genlock: not genlocked, or cannot tell.");
  std::vector<std::pair<CLI::App*, dltsync::CommandRunner>> commands;
  const auto add = [&](const char* name, const char* help, const char* example,
                       dltsync::CommandRunner (*adder)(CLI::App*)) {
    CLI::App* sub = app.add_subcommand(name, help);
    sub->footer(std::string("Example:\n  ") + example + "\nFiles: docs/formats.md. Exit status: dltsync --help.");
    commands.emplace_back(sub, adder(sub));
  };
  add("detect", "find and track AprilTags in a video or photo, with true frame times",
      "dltsync detect cam1.mp4 --out cam1_uv.csv --overlay cam1_tags.mp4", dltsync::AddDetectCommand);
  add("calibrate", "DLT coefficients per camera from a calibration object and digitised points",
      "dltsync calibrate --object calibration/gym_frame_24.json --uv cam1_uv.csv --uv cam2_uv.csv --frames 0:49 "
      "--out dlt.csv",
      dltsync::AddCalibrateCommand);
  add("sync", "time offsets between cameras from digitised markers and their DLTs",
      "dltsync sync --dlt dlt.csv --uv cam1_uv.csv --uv cam2_uv.csv --out report.json", dltsync::AddSyncCommand);
  add("reconstruct", "3D trajectories from digitised markers, DLTs and a sync report",
      "dltsync reconstruct --dlt dlt.csv --uv cam1_uv.csv --uv cam2_uv.csv --report report.json --out points3d.trc",
      dltsync::AddReconstructCommand);
  add("run", "decode, digitise, calibrate, synchronise and reconstruct, in one go",
      "dltsync run cam1.mp4 cam2.mp4 --object calibration/gym_frame_24.json --calib-frames 0:49 --out trial1\n"
      "Writes into --out: cam<N>_uv.csv, dlt.csv, report.json, points3d.csv, points3d.trc, points3d.c3d, "
      "report.html",
      dltsync::AddRunCommand);
  add("check-genlock", "are these cameras genlocked? exit 0 yes, 3 no or cannot tell",
      "dltsync check-genlock cam1.mp4 cam2.mp4 --object calibration/gym_frame_24.json",
      dltsync::AddCheckGenlockCommand);
  add("tags", "printable AprilTag sheets at true size (PDF or SVG)",
      "dltsync tags --ids 100:114 --size-mm 60 --out body_tags.pdf", dltsync::AddTagsCommand);
  add("import", "digitised data from DLTdv/Argus (xypts) or OpenPose (keypoint JSON)",
      "dltsync import openpose pose/cam1_json --fps 60 --out cam1_uv.csv", dltsync::AddImportCommand);
  add("export", "our digitised data in DLTdv's or Argus's xypts layout, to inspect in their tools",
      "dltsync export xypts --uv out/cam1_uv.csv --uv out/cam2_uv.csv --convention dltdv8 --out trial1xypts.csv",
      dltsync::AddExportCommand);
  add("render", "synthetic videos of a scene with known offsets, and their ground truth",
      "dltsync render sample_videos/giant_circles.json --out rendered/giant_circles", dltsync::AddRenderCommand);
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
