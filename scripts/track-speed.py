#!/usr/bin/env python3
"""Decoding + tracking in one run, monoslam against OpenCV on the same frames (docs/pipeline.md).

For measurement only: needs python3 with numpy and OpenCV (`pip install opencv-python-headless`).

    python3 scripts/track-speed.py FRAMES_DIR [--runs 5]

Each run, one after the other on this machine: `monoslam track FRAMES_DIR` (its wall time: listing,
decoding on one thread while tracking on another, writing the track file), then OpenCV's
`cv2.imread` of every frame followed by the same KLT loop as scripts/track-compare.py (Shi-Tomasi,
LK 21×21 with 3 levels, forward-backward 0.7 px, 150 tracks), with OpenCV's default threads.
Prints milliseconds a frame for each and the ratio.
"""
import argparse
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
    print(f"{n} frames of {a.frames}")
    print("| run | monoslam track (decode + track), ms a frame | OpenCV imread + KLT, ms a frame | OpenCV / monoslam |")
    print("|---|---|---|---|")
    for run in range(a.runs):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            subprocess.run([binary, "track", a.frames, "--out", os.path.join(tmp, "t.txt")], check=True, capture_output=True)
            ours = (time.perf_counter() - t0) / n
        t0 = time.perf_counter()
        images = [cv2.imread(os.path.join(a.frames, name), cv2.IMREAD_GRAYSCALE) for name in names]
        track_compare.opencv_klt(images)
        theirs = (time.perf_counter() - t0) / n
        print(f"| {run + 1} | {1e3 * ours:.2f} | {1e3 * theirs:.2f} | {theirs / ours:.2f}× |")


if __name__ == "__main__":
    main()
