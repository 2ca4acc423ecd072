"""One trial of a session: `dltsync run` into FOLDER/run, its log and how it
ended (status.json) beside it. Called by the Snakefile's trial rule:

    run_trial.py --dltsync BIN --folder trials/NAME -- VIDEO1 VIDEO2 --object OBJECT.json [run's options]

Everything is built in a hidden folder and renamed
into trials/NAME whole, so that an interrupted trial leaves no half-written
folder. A run that fails is recorded, and the rule still succeeds: the
session goes on, and the summary shows the failure."""
import argparse
import json
import os
import shutil
import subprocess
import time
from pathlib import Path


def last_message(log_path):
    """The line dltsync failed with ("dltsync run: ..."), else the log's last line."""
    lines = [l.strip() for l in Path(log_path).read_text(errors="replace").splitlines() if l.strip()]
    failures = [l for l in lines if l.startswith("dltsync")]
    return (failures or lines or ["no output"])[-1]


def run_trial(dltsync, arguments, folder, trial):
    partial = folder.parent / f".{folder.name}.partial"
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    status_path, log_path = partial / "status.json", partial / "dltsync.log"
    command = [dltsync, "run", *arguments, "--out", str(partial / "run"), "--status-json", str(status_path)]
    start = time.monotonic()
    with open(log_path, "w") as log:
        log.write(" ".join(command) + "\n")
        log.flush()
        exit_status = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT).returncode
    wall_s = time.monotonic() - start
    if status_path.is_file():
        status = json.loads(status_path.read_text())
    else:  # a usage error, a crash or a signal: dltsync could not say
        status = {"command": " ".join(command), "exit_status": exit_status, "message": last_message(log_path),
                  "warnings": [], "calibration": None}
    status.update({"trial": trial, "exit_status": exit_status, "wall_s": round(wall_s, 3),
                   "out": "run" if exit_status == 0 else None})
    status_path.write_text(json.dumps(status, indent=1) + "\n")
    if folder.exists():
        shutil.rmtree(folder)
    os.replace(partial, folder)


def main():
    parser = argparse.ArgumentParser(description="one dltsync run of a session's trial, recorded whole")
    parser.add_argument("--dltsync", required=True, help="the dltsync binary")
    parser.add_argument("--folder", required=True, type=Path, help="the trial's folder, made whole or not at all")
    parser.add_argument("arguments", nargs="+", help="dltsync run's arguments, but --out and --status-json")
    args = parser.parse_args()
    run_trial(args.dltsync, args.arguments, args.folder, args.folder.name)


if __name__ == "__main__":
    main()
