#!/usr/bin/env python3
"""Compares monoslam's tracks with OpenCV's on the same frames, and times OpenCV there.

For measurement only (the tracker table of docs/tracker.md): it needs python3 with numpy and OpenCV
(`pip install opencv-python-headless`), which neither the tests nor scripts/test use.

    python3 scripts/track-compare.py FRAMES_DIR OURS.txt [--reference TRACKS.txt] [--frames N]

- Runs OpenCV's KLT on the frames with the tracker's default parameters (Shi-Tomasi, quality 0.01,
  10 px apart, at most 150 tracks replenished every frame; LK 21x21, maxLevel 3, 30 iterations,
  forward-backward check 0.7 px), timing it (tracking only, decoding apart), with OpenCV's default
  threads and with one.
- Disagreement: where a track of OURS starts, a track of the other file that is within 0.5 px in
  that frame (starting there or passing by) follows the same start point; the distance between
  the two 10 frames later is their disagreement (median, 90th percentile, count).
- Track lengths of each file; forward-backward errors of each file's steps, judged by one neutral
  tracker (OpenCV's LK run back from each observation to the frame before).
"""
import argparse
import os
import sys
import time

import cv2
import numpy as np

LK = dict(winSize=(21, 21), maxLevel=3, criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))


def read_tracks(path):
    """{feature: {frame: (u, v)}} from a `frame feature dim value` file."""
    tracks = {}
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if not line:
                continue
            fr, fe, dim, val = line.replace(",", " ").split()
            obs = tracks.setdefault(int(fe), {}).setdefault(int(fr), [0.0, 0.0])
            obs[int(dim)] = float(val)
    return tracks


def write_tracks(path, tracks):
    with open(path, "w") as f:
        f.write("# frame feature dim value (OpenCV, scripts/track-compare.py)\n")
        rows = sorted((fr, fe, uv) for fe, t in tracks.items() for fr, uv in t.items())
        for fr, fe, (u, v) in rows:
            f.write(f"{fr} {fe} 0 {u:.4f}\n{fr} {fe} 1 {v:.4f}\n")


def opencv_klt(images, max_features=150, quality=0.01, min_distance=10, fb=0.7):
    tracks, live, next_id, prev = {}, [], 0, None
    start = time.perf_counter()
    for k, img in enumerate(images):
        if prev is not None and live:
            p0 = np.array([p for _, p in live], np.float32).reshape(-1, 1, 2)
            p1, st, _ = cv2.calcOpticalFlowPyrLK(prev, img, p0, None, **LK)
            p0r, st2, _ = cv2.calcOpticalFlowPyrLK(img, prev, p1, None, **LK)
            err = np.linalg.norm((p0 - p0r).reshape(-1, 2), axis=1)
            h, w = img.shape
            keep = []
            for (fid, _), q, s1, s2, e in zip(live, p1.reshape(-1, 2), st.ravel(), st2.ravel(), err):
                if s1 and s2 and e <= fb and 0 <= q[0] <= w - 1 and 0 <= q[1] <= h - 1:
                    keep.append((fid, (float(q[0]), float(q[1]))))
            live = keep
        if len(live) < max_features:
            mask = np.full(img.shape, 255, np.uint8)
            for _, (u, v) in live:
                cv2.circle(mask, (int(round(u)), int(round(v))), min_distance, 0, -1)
            corners = cv2.goodFeaturesToTrack(img, max_features - len(live), quality, min_distance, mask=mask)
            for c in [] if corners is None else corners.reshape(-1, 2):
                live.append((next_id, (float(c[0]), float(c[1]))))
                next_id += 1
        for fid, p in live:
            tracks.setdefault(fid, {})[k] = p
        prev = img
    return tracks, time.perf_counter() - start


def disagreement(ours, other, after=10, radius=0.5):
    """Our tracks' start points that a track of `other` passes within `radius` px in the same
    frame (its own start or later): how far apart the two are `after` frames later."""
    starts = {}
    for fid, t in other.items():
        for s in t:
            starts.setdefault(s, []).append(t)
    d = []
    for t in ours.values():
        s = min(t)
        if s + after not in t:
            continue
        p = np.array(t[s])
        for o in starts.get(s, []):
            if np.linalg.norm(np.array(o[s]) - p) <= radius and s + after in o:
                d.append(np.linalg.norm(np.array(t[s + after]) - np.array(o[s + after])))
                break
    return np.array(d)


def disagreement_same_ids(seeded, reference, after=10):
    """Tracks with the same id started at the same point (`track_from`): how far apart `after`
    frames later."""
    d = []
    for fid, t in seeded.items():
        r = reference.get(fid)
        s = min(t)
        if r is not None and s + after in t and s + after in r:
            d.append(np.linalg.norm(np.array(t[s + after]) - np.array(r[s + after])))
    return np.array(d)


def fb_errors(tracks, images):
    """Per step k-1 -> k of every track: OpenCV's LK from the position in k back to frame k-1, the
    distance to the position in k-1."""
    by_frame = {}
    for t in tracks.values():
        for k, p in t.items():
            if k - 1 in t and k < len(images):
                by_frame.setdefault(k, []).append((t[k - 1], p))
    errs = []
    for k, pairs in by_frame.items():
        p1 = np.array([q for _, q in pairs], np.float32).reshape(-1, 1, 2)
        p0 = np.array([q for q, _ in pairs], np.float32).reshape(-1, 2)
        back, st, _ = cv2.calcOpticalFlowPyrLK(images[k], images[k - 1], p1, None, **LK)
        e = np.linalg.norm(back.reshape(-1, 2) - p0, axis=1)
        errs.extend(e[st.ravel() == 1])
    return np.array(errs)


def lengths(tracks):
    return np.array([len(t) for t in tracks.values()])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frames")
    ap.add_argument("ours")
    ap.add_argument("--reference", help="another track file (e.g. data/s3/tracks.txt)")
    ap.add_argument("--frames-count", type=int, default=None)
    ap.add_argument("--write-opencv", help="write OpenCV's fresh tracks here")
    ap.add_argument("--write-gray", help="write the decoded frames here, raw grey bytes one after "
                    "the other (for scripts/track-bench-wasm.cjs)")
    ap.add_argument("--seeded", help="the reference's start points followed by monoslam "
                    "(cargo run --release --example track_from -- FRAMES REFERENCE OUT)")
    a = ap.parse_args()
    names = sorted(n for n in os.listdir(a.frames) if n.lower().endswith((".png", ".jpg", ".jpeg")))
    names = names[: a.frames_count] if a.frames_count else names
    t0 = time.perf_counter()
    images = [cv2.imread(os.path.join(a.frames, n), cv2.IMREAD_GRAYSCALE) for n in names]
    decode = (time.perf_counter() - t0) / len(images)
    n = len(images)
    if a.write_gray:
        with open(a.write_gray, "wb") as f:
            for img in images:
                f.write(img.tobytes())
    ours = {f: {k: p for k, p in t.items() if k < n} for f, t in read_tracks(a.ours).items()}
    ours = {f: t for f, t in ours.items() if t}
    print(f"{n} frames; OpenCV {cv2.__version__}, decoding {1e3 * decode:.1f} ms per frame")
    timings = {}
    for threads in (0, 1):
        cv2.setNumThreads(threads if threads else -1)
        best = None
        for _ in range(3):
            cv_tracks, secs = opencv_klt(images)
            best = secs if best is None else min(best, secs)
        timings[threads] = best
    cv2.setNumThreads(-1)
    print(f"OpenCV KLT: {1e3 * timings[0] / n:.2f} ms per frame (default threads), "
          f"{1e3 * timings[1] / n:.2f} ms per frame (1 thread); best of 3")
    if a.write_opencv:
        write_tracks(a.write_opencv, cv_tracks)
    others = [("OpenCV (fresh run)", cv_tracks)]
    if a.reference:
        ref = {f: {k: p for k, p in t.items() if k < n} for f, t in read_tracks(a.reference).items()}
        others.append((os.path.basename(a.reference), {f: t for f, t in ref.items() if t}))
    print("\ndisagreement of the same start points after 10 frames (px)")
    for name, other in others:
        d = disagreement(ours, other)
        if len(d):
            print(f"  vs {name}: median {np.median(d):.3f}, 90th pct {np.percentile(d, 90):.3f}, "
                  f"max {d.max():.3f} over {len(d)} start points")
        else:
            print(f"  vs {name}: no common start points")
    if a.seeded and a.reference:
        seeded = {f: {k: p for k, p in t.items() if k < n} for f, t in read_tracks(a.seeded).items()}
        d = disagreement_same_ids({f: t for f, t in seeded.items() if t}, others[-1][1])
        print(f"  vs {others[-1][0]}, its own start points followed by monoslam: median {np.median(d):.3f}, "
              f"90th pct {np.percentile(d, 90):.3f}, max {d.max():.3f} over {len(d)} tracks")
    print("\ntrack lengths (frames) and forward-backward errors (px, by OpenCV's LK back one frame)")
    for name, t in [("ours", ours)] + others:
        L = lengths(t)
        e = fb_errors(t, images)
        print(f"  {name}: {len(L)} tracks, length median {np.median(L):.0f}, mean {L.mean():.1f}; "
              f"fb error median {np.median(e):.3f}, 95th pct {np.percentile(e, 95):.3f} over {len(e)} steps")


if __name__ == "__main__":
    sys.exit(main())
