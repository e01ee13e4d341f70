#!/usr/bin/python3
"""Checks that an HDF5 file has robomimic's dataset layout.

The layout robomimic's SequenceDataset and Diffusion Policy's robomimic loaders
read (https://robomimic.github.io/docs/datasets/overview.html). Needs Debian's
python3-h5py and python3-numpy. Prints one summary line and exits 0, or prints
what failed (file, object, expected vs found) and exits 1.

  robomimic_check.py FILE [--demos N] [--image-key K]... [--depth-key K]...
"""

import argparse
import json
import sys

import h5py
import numpy as np


class LayoutError(Exception):
    pass


def expect(condition, where, expected, found):
    if not condition:
        raise LayoutError(f"{where}: expected {expected}, found {found}")


def check_env_args(data):
    expect("env_args" in data.attrs, "data", "attribute env_args", "none")
    text = data.attrs["env_args"]
    if isinstance(text, bytes):
        text = text.decode("utf-8")
    try:
        env_args = json.loads(text)
    except (TypeError, ValueError) as e:
        raise LayoutError(f"data.attrs[env_args]: expected JSON, found {text!r} ({e})")
    expect(isinstance(env_args, dict), "data.attrs[env_args]", "a JSON object", type(env_args))
    # robomimic's EnvUtils.get_env_type reads "type" (its overview page says env_type).
    if "type" not in env_args and "env_type" in env_args:
        raise LayoutError("data.attrs[env_args]: expected key type (what robomimic's "
                          "get_env_type reads), found env_type")
    for key, kind in (("env_name", str), ("type", int), ("env_kwargs", dict)):
        expect(isinstance(env_args.get(key), kind), f"data.attrs[env_args][{key}]",
               kind.__name__, repr(env_args.get(key)))


def check_image(where, array, n):
    expect(array.dtype == np.uint8 and array.ndim == 4 and array.shape[0] == n
           and array.shape[3] == 3, where, f"uint8 {n}×H×W×3", f"{array.dtype} {array.shape}")
    frames = array[()].reshape(n, -1).astype(np.float64)
    flat = [i for i, s in enumerate(frames.std(axis=1)) if not s > 1]
    expect(not flat, where, "frames with pixel std > 1", f"flat frames {flat[:5]}")


def check_depth(where, array, n):
    expect(array.dtype == np.float32 and array.ndim == 4 and array.shape[0] == n
           and array.shape[3] == 1, where, f"float32 {n}×H×W×1", f"{array.dtype} {array.shape}")
    expect(np.isfinite(array[()]).all(), where, "finite depth", "NaN or infinity")


def check_demo(demo, name, args):
    expect("num_samples" in demo.attrs, name, "attribute num_samples", "none")
    n = int(demo.attrs["num_samples"])
    for key in ("actions", "rewards", "dones", "obs", "next_obs"):
        expect(key in demo, name, key, sorted(demo.keys()))
    actions = demo["actions"]
    expect(actions.ndim == 2 and np.issubdtype(actions.dtype, np.floating), f"{name}/actions",
           "a 2-D float array", f"{actions.dtype} {actions.shape}")
    expect(actions.shape[0] == n, f"{name}/actions", f"num_samples = {n} rows", actions.shape[0])
    for key in ("rewards", "dones"):
        expect(demo[key].shape == (n,), f"{name}/{key}", f"shape ({n},)", demo[key].shape)
    expect(demo["dones"][-1] == 1, f"{name}/dones", "last element 1", demo["dones"][-1])
    obs_keys = sorted(demo["obs"].keys())
    expect(sorted(demo["next_obs"].keys()) == obs_keys, f"{name}/next_obs", f"keys {obs_keys}",
           sorted(demo["next_obs"].keys()))
    for group in ("obs", "next_obs"):
        for key in obs_keys:
            dataset = demo[group][key]
            expect(dataset.shape[:1] == (n,), f"{name}/{group}/{key}", f"first dimension {n}",
                   dataset.shape)
        for key in args.image_key:
            expect(key in demo[group], f"{name}/{group}", f"image key {key}", obs_keys)
            check_image(f"{name}/{group}/{key}", demo[group][key], n)
        for key in args.depth_key:
            expect(key in demo[group], f"{name}/{group}", f"depth key {key}", obs_keys)
            check_depth(f"{name}/{group}/{key}", demo[group][key], n)
    return n, obs_keys


def check_file(f, args):
    expect("data" in f, "/", "group data", sorted(f.keys()))
    data = f["data"]
    expect("total" in data.attrs, "data", "attribute total (written by Finish)", "none")
    check_env_args(data)
    names = sorted(data.keys(), key=lambda k: (len(k), k))
    expected = [f"demo_{i}" for i in range(len(names))]
    expect(names == expected, "data", f"demos {expected[:3]}..", names[:5])
    if args.demos is not None:
        expect(len(names) == args.demos, "data", f"{args.demos} demos", len(names))
    total, keys = 0, set()
    for name in names:
        n, obs_keys = check_demo(data[name], f"data/{name}", args)
        total += n
        keys.update(obs_keys)
    expect(int(data.attrs["total"]) == total, "data.attrs[total]",
           f"the sum of num_samples {total}", int(data.attrs["total"]))
    for key, mask in f.get("mask", {}).items():
        for entry in mask[()]:
            entry = entry.decode("utf-8") if isinstance(entry, bytes) else entry
            expect(entry in data, f"mask/{key}", "names of existing demos", entry)
    return f"{len(names)} demos, {total} samples, obs keys {sorted(keys)}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--demos", type=int, help="the expected number of demos")
    parser.add_argument("--image-key", action="append", default=[],
                        help="obs key of uint8 N×H×W×3 images, not blank (repeatable)")
    parser.add_argument("--depth-key", action="append", default=[],
                        help="obs key of float32 N×H×W×1 depth, finite (repeatable)")
    args = parser.parse_args()
    try:
        with h5py.File(args.file, "r") as f:
            summary = check_file(f, args)
    except (LayoutError, OSError, KeyError) as e:
        print(f"{args.file}: {e}")
        return 1
    print(f"{args.file}: robomimic layout ok: {summary}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
