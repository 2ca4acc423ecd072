"""The session summary's patterns (pipeline/workflow/scripts/summarise.py) on
made-up sessions whose answer is known: a genlocked camera that slips in one
trial, free-running cameras drifting by a line with one trial a frame off,
cameras started by hand (no pattern: nothing flagged), and failed or
undetermined trials, which have no offset and take no part."""
import random
import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "pipeline" / "workflow" / "scripts"))
import summarise  # noqa: E402

TOLERANCE_S = 0.0005


def trial(name, offset_s=None, half_width_s=0.00005, determined=True, failed=False):
    if failed:
        return {"trial": name, "status": {"exit_status": 1, "message": "cam2.mp4: cannot open"}, "report": None}
    cameras = [{"name": "cam1", "offset_s": 0.0, "ci95_s": [0.0, 0.0], "rate": 1.0, "note": ""}]
    cameras.append({"name": "cam2", "offset_s": offset_s, "rate": 1.0,
                    "ci95_s": [offset_s - half_width_s, offset_s + half_width_s],
                    "note": "" if determined else "3 offsets fit nearly as well"})
    report = {"reference": "cam1", "determined": determined, "tolerance_s": TOLERANCE_S, "cameras": cameras,
              "genlock": "undetermined" if not determined else "not-genlocked", "frames_used": 99,
              "markers_used": 6, "global_rms_distance": 0.0003, "interval_includes": ["digitising noise"]}
    return {"trial": name, "status": {"exit_status": 0, "message": "", "calibration": None}, "report": report}


class CameraPattern(unittest.TestCase):
    def test_a_genlocked_camera_that_slips_in_one_trial_is_flagged_there(self):
        trials = [trial(f"t{i}", 0.00002 * (-1) ** i) for i in range(6)]
        trials.insert(3, trial("slipped", 0.0012))
        kind, line, flags, points = summarise.camera_pattern(trials, "cam2")
        self.assertEqual(kind, summarise.KIND_GENLOCKED)
        self.assertEqual(list(flags), ["slipped"])
        self.assertIsNone(line)
        self.assertEqual(len(points), 7)

    def test_a_trial_a_frame_off_the_sessions_drift_is_flagged(self):
        trials = [trial(f"t{i}", 0.010 + 0.0003 * i + 0.00001 * (-1) ** i) for i in range(8)]
        trials[5] = trial("t5", 0.010 + 0.0003 * 5 + 0.020)  # a dropped frame at 50 fps
        kind, line, flags, _ = summarise.camera_pattern(trials, "cam2")
        self.assertEqual(kind, summarise.KIND_FREE)
        self.assertEqual(list(flags), ["t5"])
        self.assertAlmostEqual(line[0], 0.0003, delta=0.00003)

    def test_cameras_started_by_hand_have_no_pattern_to_break(self):
        rng = random.Random(7)
        trials = [trial(f"t{i}", rng.uniform(-0.02, 0.02)) for i in range(12)]
        self.assertEqual(summarise.camera_pattern(trials, "cam2").flags, {})

    def test_failed_and_undetermined_trials_take_no_part(self):
        trials = [trial(f"t{i}", 0.0) for i in range(3)]
        trials += [trial("failed", failed=True), trial("periodic", 1.5, determined=False)]
        pattern = summarise.camera_pattern(trials, "cam2")
        self.assertEqual(pattern.kind, summarise.KIND_GENLOCKED)
        self.assertEqual(pattern.flags, {})
        self.assertEqual(sorted(pattern.points), ["t0", "t1", "t2"])
        patterns = {"cam2": pattern}
        rows = {t["trial"]: summarise.trial_row(t, ["cam2"], patterns) for t in trials}
        self.assertEqual(rows["periodic"]["cam2_offset_ms"], "")
        self.assertEqual(rows["periodic"]["verdict"], "undetermined")
        self.assertEqual(rows["failed"]["verdict"], "failed")
        self.assertEqual(rows["failed"]["message"], "cam2.mp4: cannot open")
        self.assertEqual(rows["t1"]["cam2_offset_ms"], "0.0000")

    def test_too_few_free_running_trials_are_not_judged(self):
        trials = [trial("a", 0.010), trial("b", 0.011), trial("c", 0.050)]
        pattern = summarise.camera_pattern(trials, "cam2")
        self.assertEqual((pattern.kind, pattern.line, pattern.flags), (summarise.KIND_FREE, None, {}))


if __name__ == "__main__":
    unittest.main()
