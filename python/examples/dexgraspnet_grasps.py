"""Evaluate a DexGraspNet object's released grasps from Python.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/dexgraspnet_grasps.py [SHARED_DATA]

Reads the grasps as DexGraspNet stores them (dataset/<code>.npy: a qpos dict
and a scale per grasp), builds the poses and joints arrays a DexGraspNet
user has, and asks gdbench whether each holds under the `dexgraspnet`
protocol.
"""

import os
import sys

import numpy as np

import gdbench

data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../../shared/data")
code = "core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03"
hand = gdbench.Hand(f"{data}/hands/dexgraspnet_shadow/shadow_hand_wrist_free.xml",
                    asset_root=f"{data}/hands/dexgraspnet_shadow/meshes")
records = np.load(f"{data}/dexgraspnet_sample/dataset/{code}.npy", allow_pickle=True)
scale = records[0]["scale"]
grasps = [r["qpos"] for r in records if r["scale"] == scale][:8]


def root_pose(qpos):
    """DexGraspNet's hand root in the object frame: WRJT (m), R = Rz Ry Rx of WRJR (rad)."""
    cx, cy, cz = np.cos([qpos["WRJRx"], qpos["WRJRy"], qpos["WRJRz"]])
    sx, sy, sz = np.sin([qpos["WRJRx"], qpos["WRJRy"], qpos["WRJRz"]])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    pose = np.eye(4)
    pose[:3, :3] = rz @ ry @ rx
    pose[:3, 3] = [qpos["WRJTx"], qpos["WRJTy"], qpos["WRJTz"]]
    return pose


mug = gdbench.Object(f"{data}/dexgraspnet_sample/meshdata/{code}", scale=scale)
poses = np.stack([root_pose(q) for q in grasps])                            # N×4×4
joints = np.array([[q[name] for name in hand.joint_names] for q in grasps])  # N×dof
result = gdbench.evaluate(hand, mug, poses, joints, protocol="dexgraspnet", threads=2)
for i, (verdict, outcome) in enumerate(zip(result["verdict"], result["outcome"])):
    print(f"grasp {i}: {verdict:6} {outcome:18} penetration {result['penetration_max_mm'][i]:.1f} mm")
print(f"held {int(result['success'].sum())} of {len(grasps)}")
