"""GraspDreamer Bench from Python (docs/python.md).

Frames and units: metres, radians; a grasp's root pose is the hand's root in
the object's frame O (the object rests at the identity of the world).
"""

import os
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
PathLike = Union[str, os.PathLike]

class InputError(ValueError):
    """Bad input: the message names the file, key or array, what was expected and found."""

class ResultsError(RuntimeError):
    """A run folder that cannot be read (a missing or foreign file)."""

class Hand:
    """A robot hand: a built-in name ('allegro', 'shadow', 'robotiq-2f85'), or a URDF/MJCF file."""

    def __init__(self, name_or_path: str, asset_root: str = "") -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]:
        """The order of a joints array's columns."""
    @property
    def dof(self) -> int: ...
    @property
    def joint_limits(self) -> npt.NDArray[np.float64]:
        """dof×2: lower and upper limit of each joint (rad, or m for a slide)."""
    def open_joints(self) -> List[float]: ...

class Object:
    """An object's convex pieces in its frame O, in metres."""

    def __init__(self, path: PathLike, scale: float = 1.0, annotations: PathLike = "") -> None:
        """A folder holding an object (DexGraspNet's coacd/decomposed.obj, an object MJCF/URDF,
        meshes) or a mesh file whose groups are its pieces, scaled by `scale`."""
    @property
    def name(self) -> str: ...
    @property
    def piece_labels(self) -> List[str]: ...
    @property
    def mass_kg(self) -> float:
        """The object's own mass; 0: the protocol's density."""
    @property
    def num_pieces(self) -> int: ...
    @property
    def bounds(self) -> npt.NDArray[np.float64]:
        """2×3: lowest and highest corner of the pieces' bounding box (m)."""

class Scene:
    """A hand and an object compiled under a success protocol."""

    def __init__(
        self,
        hand: Hand,
        object: Object,
        protocol: str = "dexgraspnet",
        overrides: Mapping[str, Any] = ...,
        support_z: Optional[float] = None,
    ) -> None: ...
    def evaluate(self, poses: ArrayLike, joints: ArrayLike, threads: int = 1) -> Dict[str, Any]:
        """poses: N×4×4 or N×7 (x, y, z, qw, qx, qy, qz); joints: N×dof in Hand.joint_names
        order. Keys: verdict, outcome, reason (lists of str); success (bool array);
        penetration_max_mm, max_translation_mm, max_rotation_deg, n_contacts, sim_seconds
        (arrays); diagnostics (list of dicts). The GIL is released."""
    @property
    def protocol(self) -> Dict[str, Any]: ...

def evaluate(
    hand: Hand,
    object: Object,
    poses: ArrayLike,
    joints: ArrayLike,
    protocol: str = "dexgraspnet",
    overrides: Mapping[str, Any] = ...,
    support_z: Optional[float] = None,
    threads: int = 1,
) -> Dict[str, Any]: ...
def retarget(
    hand: Hand, keypoints: ArrayLike, grasp_type: str = "", right_hand: bool = True
) -> Dict[str, Any]:
    """T×21×3 keypoints (OpenPose/MediaPipe order, m) -> q (T×dof), root_pose (T×4×4),
    scale, loss (T), tip_error_mm (T)."""

class Run:
    """A run folder written by `gdbench run` or `gdbench eval`."""

    def __init__(self, dir: PathLike) -> None: ...
    def trials(self) -> List[Dict[str, Any]]: ...
    def columns(self) -> Dict[str, Union[List[str], npt.NDArray[Any]]]:
        """Keys as lists, metrics and timings (timing_<name>) as float64 arrays, NaN where
        missing: pandas.DataFrame(run.columns())."""
    def summary(self) -> Dict[str, Any]: ...
    def config(self) -> str: ...
    def __len__(self) -> int: ...
