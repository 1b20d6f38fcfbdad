#!/usr/bin/env python3
"""Decoding + tracking in one run, monoslam against OpenCV on the same frames (docs/pipeline.md).

For measurement only: needs python3 with numpy and OpenCV (`pip install opencv-python-headless`).

    python3 scripts/track-speed.py FRAMES_DIR [--runs 5]

Each run, one after the other on this machine: `monoslam track FRAMES_DIR` (its wall time: listing,
decoding on one thread while tracking on another, writing the track file), with its default tracker
(the affine check on) and with frame-to-frame Lucas-Kanade only (`"affine_dissimilarity": null`, the
same algorithm as OpenCV's loop), then OpenCV's
`cv2.imread` of every frame followed by the same KLT loop as scripts/track-compare.py (Shi-Tomasi,
LK 21×21 with 3 levels, forward-backward 0.7 px, 150 tracks), with OpenCV's default threads.
Prints milliseconds a frame for each and OpenCV's time over monoslam's.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import cv2

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
track_compare = __import__("track-compare")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("frames")
    p.add_argument("--runs", type=int, default=5)
    a = p.parse_args()
    names = sorted(n for n in os.listdir(a.frames) if n.lower().endswith((".png", ".jpg", ".jpeg")))
    n = len(names)
    binary = os.path.join(ROOT, "target", "release", "monoslam")
    h, w = cv2.imread(os.path.join(a.frames, names[0]), cv2.IMREAD_GRAYSCALE).shape
    # A camera of the frames' size (tracking does not use its intrinsics) to carry the tracker section.
    klt_only = {"camera": {"width": w, "height": h, "fx": w, "fy": w, "cx": w / 2, "cy": h / 2},
                "tracker": {"affine_dissimilarity": None}}
    print(f"{n} frames of {a.frames}")
    print("| run | monoslam track, default (affine check), ms a frame | monoslam track, LK only | "
          "OpenCV imread + KLT | OpenCV / monoslam default | OpenCV / monoslam LK only |")
    print("|---|---|---|---|---|---|")
    for run in range(a.runs):
        with tempfile.TemporaryDirectory() as tmp:
            config = os.path.join(tmp, "klt.json")
            with open(config, "w") as f:
                json.dump(klt_only, f)
            times = []
            for extra in [[], ["--config", config]]:
                t0 = time.perf_counter()
                subprocess.run([binary, "track", a.frames, "--out", os.path.join(tmp, "t.txt")] + extra, check=True,
                               capture_output=True)
                times.append((time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        images = [cv2.imread(os.path.join(a.frames, name), cv2.IMREAD_GRAYSCALE) for name in names]
        track_compare.opencv_klt(images)
        theirs = (time.perf_counter() - t0) / n
        ours, lk = times
        print(f"| {run + 1} | {1e3 * ours:.2f} | {1e3 * lk:.2f} | {1e3 * theirs:.2f} | {theirs / ours:.2f}× "
              f"| {theirs / lk:.2f}× |")


if __name__ == "__main__":
    main()
