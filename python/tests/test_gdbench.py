"""Tests of the gdbench Python module (run by ctest: python_module).

Needs Debian's python3 with python3-numpy, the module on PYTHONPATH, the
gdbench binary (GD_GDBENCH) and ../shared (GD_SHARED_DIR).
"""

import os
import pickle
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np

import gdbench

SHARED = os.environ.get("GD_SHARED_DIR", os.path.join(os.path.dirname(__file__), "../../../shared"))
GDBENCH = os.environ.get("GD_GDBENCH", "gdbench")
SAMPLE = os.path.join(SHARED, "data/dexgraspnet_sample")
DGN_SHADOW = os.path.join(SHARED, "data/hands/dexgraspnet_shadow")
KEYPOINTS = os.path.join(SHARED, "data/real_demos/dex_retargeting/human_joint_right.pkl")


def need(path):
    if not os.path.exists(path):
        raise unittest.SkipTest(f"needs {path}")


class EvalRun:
    """One `gdbench eval` of the DexGraspNet sample's grasps (8 per object), shared."""

    _dir = None

    @classmethod
    def path(cls):
        if cls._dir is None:
            need(SAMPLE)
            cls._tmp = tempfile.TemporaryDirectory(prefix="gdbench-py-")
            cls._dir = os.path.join(cls._tmp.name, "eval")
            subprocess.run(
                [GDBENCH, "eval", "--benchmark", "dexgraspnet", "--root", SAMPLE, "--hand",
                 os.path.join(DGN_SHADOW, "shadow_hand_wrist_free.xml"), "--asset-root",
                 os.path.join(DGN_SHADOW, "meshes"), "--grasps-per-object", "8", "--protocol",
                 "dexgraspnet", "--out", cls._dir, "--no-progress"],
                check=True, stdout=subprocess.DEVNULL)
        return cls._dir


def dgn_hand():
    return gdbench.Hand(os.path.join(DGN_SHADOW, "shadow_hand_wrist_free.xml"),
                        asset_root=os.path.join(DGN_SHADOW, "meshes"))


def grasps_of(trials, hand):
    """The executed grasps of a run's trials: poses N×7, joints N×dof in the hand's order."""
    poses = np.array([t["details"]["grasp_W"]["pose"] for t in trials])
    joints = np.array([[t["details"]["grasp_W"]["joints"][name] for name in hand.joint_names]
                       for t in trials])
    return poses, joints


class HandsAndObjects(unittest.TestCase):
    def test_builtin_hands_give_their_joints_and_limits(self):
        allegro = gdbench.Hand("allegro")
        self.assertEqual(allegro.dof, 16)
        self.assertEqual(len(allegro.joint_names), 16)
        limits = allegro.joint_limits
        self.assertEqual(limits.shape, (16, 2))
        self.assertTrue((limits[:, 0] < limits[:, 1]).all())
        open_q = np.array(allegro.open_joints())
        self.assertTrue(((open_q >= limits[:, 0]) & (open_q <= limits[:, 1])).all())

    def test_a_dexgraspnet_object_loads_at_its_scale(self):
        need(SAMPLE)
        folder = os.path.join(SAMPLE, "meshdata/core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03")
        unit = gdbench.Object(folder)
        half = gdbench.Object(folder, scale=0.1)
        self.assertGreater(unit.num_pieces, 1)
        np.testing.assert_allclose(half.bounds, 0.1 * unit.bounds, rtol=1e-12, atol=1e-15)

    def test_a_missing_hand_or_object_names_the_path(self):
        with self.assertRaisesRegex(ValueError, "no-such-hand"):
            gdbench.Hand("/tmp/no-such-hand.xml")
        with self.assertRaisesRegex(ValueError, "no-such-object.obj"):
            gdbench.Object("/tmp/no-such-object.obj")


class Evaluation(unittest.TestCase):
    def test_verdicts_match_gdbench_eval_on_the_same_grasps(self):
        run = gdbench.Run(EvalRun.path())
        trials = run.trials()
        self.assertEqual(len(trials), 24)
        hand = dgn_hand()
        by_object = {}
        for t in trials:
            by_object.setdefault((t["object"], t["details"]["scale"]), []).append(t)
        agree = 0
        for (code, scale), group in sorted(by_object.items()):
            obj = gdbench.Object(os.path.join(SAMPLE, "meshdata", code), scale=scale)
            poses, joints = grasps_of(group, hand)
            result = gdbench.evaluate(hand, obj, poses, joints, protocol="dexgraspnet", threads=2)
            for t, success, outcome in zip(group, result["success"], result["outcome"]):
                self.assertEqual(bool(success), t["status"] == "success", (code, t["grasp_index"]))
                self.assertEqual(outcome, t["outcome"], (code, t["grasp_index"]))
                agree += 1
        self.assertEqual(agree, 24)
        statuses = {t["status"] for t in trials}
        self.assertEqual(statuses, {"success", "failed"})  # both kinds of verdict are compared

    def test_4x4_and_7_vector_poses_and_strided_arrays_agree(self):
        run = gdbench.Run(EvalRun.path())
        mugs = [t for t in run.trials() if t["object"].startswith("core-mug")]
        # One object at one scale: DexGraspNet's records of an object differ in scale.
        trials = [t for t in mugs if t["details"]["scale"] == mugs[0]["details"]["scale"]][:4]
        self.assertGreaterEqual(len(trials), 2)
        hand = dgn_hand()
        obj = gdbench.Object(os.path.join(SAMPLE, "meshdata", trials[0]["object"]),
                             scale=trials[0]["details"]["scale"])
        poses, joints = grasps_of(trials, hand)
        matrices = np.zeros((len(poses), 4, 4))
        for i, (x, y, z, qw, qx, qy, qz) in enumerate(poses):
            r = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                          [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                          [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
            matrices[i, :3, :3], matrices[i, :3, 3], matrices[i, 3, 3] = r, (x, y, z), 1
        scene = gdbench.Scene(hand, obj, "dexgraspnet")
        a = scene.evaluate(poses, joints)
        b = scene.evaluate(matrices, joints)
        # Non-contiguous: every other column of a wider array.
        wide = np.zeros((len(joints), 2 * hand.dof))
        wide[:, ::2] = joints
        c = scene.evaluate(np.asfortranarray(poses), wide[:, ::2])
        self.assertEqual(a["verdict"], b["verdict"])
        self.assertEqual(a["verdict"], c["verdict"])
        np.testing.assert_allclose(a["penetration_max_mm"], c["penetration_max_mm"])
        self.assertEqual(a["success"].tolist(),
                         [t["status"] == "success" for t in trials])

    def test_bad_arrays_raise_and_nan_grasps_are_refused_not_crashed(self):
        need(SAMPLE)
        hand = gdbench.Hand("shadow")
        obj = gdbench.Object(os.path.join(SAMPLE, "meshdata/ddg-gd_banana_poisson_002"), scale=0.1)
        scene = gdbench.Scene(hand, obj, overrides={"test_time": 0.2})
        poses = np.tile([0, 0, 0.3, 1, 0, 0, 0], (2, 1)).astype(float)
        joints = np.zeros((2, hand.dof))
        with self.assertRaisesRegex(ValueError, r"poses: expected N×4×4 or N×7.*\(2, 3\)"):
            scene.evaluate(poses[:, :3], joints)
        with self.assertRaisesRegex(ValueError, rf"joints: expected \(2, {hand.dof}\).*\(2, 3\)"):
            scene.evaluate(poses, joints[:, :3])
        with self.assertRaisesRegex(ValueError, "poses: expected a numeric array"):
            scene.evaluate(np.array([["a"] * 7] * 2), joints)
        with self.assertRaisesRegex(ValueError, "no such field"):
            gdbench.Scene(hand, obj, overrides={"test_tme": 1})
        with self.assertRaisesRegex(ValueError, "unknown success protocol 'isaac'"):
            gdbench.Scene(hand, obj, protocol="isaac")
        poses[1, 2] = np.nan
        result = scene.evaluate(poses, joints)
        self.assertEqual(result["outcome"][1], "invalid_input")
        self.assertEqual(result["verdict"][1], "error")
        self.assertNotEqual(result["outcome"][0], "invalid_input")

    def test_the_gil_is_released_during_a_batch(self):
        # While a batch runs in another thread, this thread keeps running
        # Python: with the GIL held it could not count at all.
        need(SAMPLE)
        run = gdbench.Run(EvalRun.path())
        trials = run.trials()[:8]
        hand = dgn_hand()
        obj = gdbench.Object(os.path.join(SAMPLE, "meshdata", trials[0]["object"]),
                             scale=trials[0]["details"]["scale"])
        scene = gdbench.Scene(hand, obj)
        poses, joints = grasps_of([t for t in trials if t["object"] == trials[0]["object"]], hand)
        done = threading.Event()
        worker = threading.Thread(target=lambda: (scene.evaluate(poses, joints), done.set()))
        count = 0
        worker.start()
        time.sleep(0.05)  # let the worker enter the batch
        while not done.is_set():
            count += 1
        worker.join()
        self.assertGreater(count, 1000)


class Retargeting(unittest.TestCase):
    # Bounds on the largest change of any joint between consecutive frames
    # of the 621 MediaPipe frames (rad). The keypoints themselves jump (up to
    # 85 mm in one frame, 57 mm at the 99th percentile): measured, the
    # largest joint step is 0.74 rad (Allegro) and 0.70 rad (Shadow), the
    # 99th percentile 0.47. A retargeter that lost the hand (a flip across a
    # joint's range, about 1.6 rad) would pass neither bound.
    MAX_STEP_RAD = 1.0
    P99_STEP_RAD = 0.55

    def keypoints(self):
        need(KEYPOINTS)
        with open(KEYPOINTS, "rb") as f:
            return np.stack(pickle.load(f))

    def test_real_keypoints_retarget_within_limits_and_smoothly(self):
        keypoints = self.keypoints()
        self.assertEqual(keypoints.shape, (621, 21, 3))
        for name in ("allegro", "shadow"):
            hand = gdbench.Hand(name)
            out = gdbench.retarget(hand, keypoints)
            q = out["q"]
            self.assertEqual(q.shape, (621, hand.dof), name)
            self.assertEqual(out["root_pose"].shape, (621, 4, 4), name)
            limits = hand.joint_limits
            self.assertTrue((q >= limits[:, 0] - 1e-9).all() and (q <= limits[:, 1] + 1e-9).all(),
                            name)
            steps = np.abs(np.diff(q, axis=0)).max(axis=1)
            step = steps.max()
            self.assertLess(step, self.MAX_STEP_RAD, name)
            self.assertLess(np.percentile(steps, 99), self.P99_STEP_RAD, name)
            # The fingers move: a retargeter that ignored the input would not.
            self.assertGreater(np.ptp(q, axis=0).max(), 0.5, name)
            print(f"{name}: scale {out['scale']:.3f}, largest joint step {step:.3f} rad, "
                  f"mean fingertip error {out['tip_error_mm'].mean():.1f} mm")

    def test_bad_keypoints_raise(self):
        hand = gdbench.Hand("allegro")
        with self.assertRaisesRegex(ValueError, r"keypoints: expected T×21×3.*\(5, 20, 3\)"):
            gdbench.retarget(hand, np.zeros((5, 20, 3)))
        bad = np.zeros((2, 21, 3))
        bad[1, 4, 0] = np.inf
        with self.assertRaisesRegex(ValueError, r"keypoints\[1, 4\]: not finite"):
            gdbench.retarget(hand, bad)
        with self.assertRaisesRegex(ValueError, "parallel jaw"):
            gdbench.retarget(gdbench.Hand("robotiq-2f85"), np.zeros((2, 21, 3)))


class Example(unittest.TestCase):
    def test_the_readme_example_runs_on_the_sample(self):
        need(SAMPLE)
        example = os.path.join(os.path.dirname(__file__), "../examples/dexgraspnet_grasps.py")
        out = subprocess.run([sys.executable, example, os.path.join(SHARED, "data")], check=True,
                             capture_output=True, text=True).stdout
        self.assertEqual(out.count("grasp "), 8, out)
        self.assertRegex(out, r"held \d of 8")


class Runs(unittest.TestCase):
    def test_a_mini_run_reads_back_as_the_cli_reports_it(self):
        with tempfile.TemporaryDirectory(prefix="gdbench-py-mini-") as tmp:
            suite = os.path.join(tmp, "mini.yaml")
            with open(suite, "w") as f:
                f.write("suite: mini-py\n"
                        "benchmarks:\n  - {name: mini, split: mini, objects: [mini-mug, mini-knife]}\n"
                        "hands: [allegro]\nmethods: [heuristic-palm-facing]\nprotocol: dexgraspnet\n")
            out = os.path.join(tmp, "run")
            subprocess.run([GDBENCH, "run", suite, "--out", out, "--no-progress"], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            run = gdbench.Run(out)
            trials = run.trials()
            # The mug's two tasks and the knife's two.
            self.assertEqual(sorted((t["object"], t["task"]) for t in trials),
                             [("mini-knife", "cut"), ("mini-knife", "handover"),
                              ("mini-mug", "drink"), ("mini-mug", "handover")])
            columns = run.columns()
            rows = run.summary()["rows"]
            self.assertEqual(len(rows), 1)
            self.assertAlmostEqual(rows[0]["success"], float(np.mean(columns["success"])))
            self.assertIn("mini-py", run.config())

    def test_a_run_reads_as_trials_columns_summary_and_config(self):
        run = gdbench.Run(EvalRun.path())
        trials = run.trials()
        columns = run.columns()
        self.assertEqual(len(run), len(trials))
        self.assertEqual(columns["trial_id"], [t["trial_id"] for t in trials])
        success = columns["success"]
        self.assertEqual(success.dtype, np.float64)
        self.assertEqual(success.tolist(), [t["metrics"]["success"] for t in trials])
        summary = run.summary()
        self.assertIn("rows", summary)
        self.assertIn("protocol:", run.config())

    def test_a_folder_without_a_run_raises(self):
        with tempfile.TemporaryDirectory() as empty:
            with self.assertRaises(gdbench.ResultsError):
                gdbench.Run(empty)


if __name__ == "__main__":
    unittest.main()
