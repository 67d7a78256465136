#!/usr/bin/env python3
"""A stand-in for your own object detector (docs/own-detector.md): boxes found by colour
in a dataset's rendered images, written as the dataset's detections.csv.

It is "trained" on the labelled frames of the recording: each class's colour is the
median chromaticity (r, g, b over their sum, which the renderer's shading does not
change) of the pixels inside that class's boxes in the first --train frames, and the
background's are the most frequent chromaticities outside every box. Then every image
is segmented by nearest chromaticity, and each run of image columns holding a class's
pixels becomes one box (two objects of a class side by side merge, as a real
detector's boxes do). Boxes are written centre and size in pixels, score 1.

    /usr/bin/python3 examples/python/colour_detector.py DATASET [--train 20]

The dataset's own detections.csv is kept as detections_simulated.csv.
"""
import argparse
import csv
import json
import os
import shutil

import matplotlib.image
import numpy as np


def chroma(image):
    """(H, W, 3) float image -> chromaticity and brightness."""
    total = image.sum(axis=2, keepdims=True)
    return image / np.maximum(total, 1e-6), total[..., 0]


def read_image(path):
    img = matplotlib.image.imread(path)  # RGB floats in [0, 1] (PNG)
    return img[..., :3].astype(np.float64)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset")
    p.add_argument("--train", type=int, default=20, help="labelled frames to learn the colours from")
    p.add_argument("--max-distance", type=float, default=0.02, help="chromaticity distance that still matches a class")
    p.add_argument("--min-pixels", type=int, default=30, help="pixels a box needs")
    a = p.parse_args()
    images = os.path.join(a.dataset, "images")
    frames = sorted(int(f[:6]) for f in os.listdir(images) if f.endswith(".png"))
    det_path = os.path.join(a.dataset, "detections.csv")
    simulated = os.path.join(a.dataset, "detections_simulated.csv")
    if not os.path.exists(simulated):
        shutil.copyfile(det_path, simulated)
    # Boxes are in the camera's pixels (meta.json camera), the images may be rendered
    # smaller (meta.json images): image pixel = box pixel * scale.
    meta = json.load(open(os.path.join(a.dataset, "meta.json")))
    scale = meta["images"]["width"] / meta["camera"]["width"]
    labels = {}
    with open(simulated, newline="") as f:
        for row in csv.DictReader(f):
            labels.setdefault(int(row["frame"]), []).append(
                (row["class"], *(scale * float(row[k]) for k in ("u", "v", "w", "h"))))

    # Training: each class's median chromaticity inside its boxes.
    samples, background = {}, []
    for frame in frames[: a.train]:
        c, bright = chroma(read_image(os.path.join(images, "%06d.png" % frame)))
        height, width = bright.shape
        outside = np.ones((height, width), bool)
        for cls, u, v, w, h in labels.get(frame, []):
            # the middle half of the box: mostly the object, little background
            cols = np.arange(int(u - w / 4), int(u + w / 4) + 1) % width
            rows = np.clip(np.arange(int(v - h / 4), int(v + h / 4) + 1), 0, height - 1)
            samples.setdefault(cls, []).append(c[np.ix_(rows, cols)].reshape(-1, 3))
            cols = np.arange(int(u - w / 2), int(u + w / 2) + 1) % width
            rows = np.clip(np.arange(int(v - h / 2), int(v + h / 2) + 1), 0, height - 1)
            outside[np.ix_(rows, cols)] = False
        background.append(c[outside][::7])
    classes = sorted(samples)
    centres = np.array([np.median(np.concatenate(samples[k]), axis=0) for k in classes])
    # The background (walls, floor, ceiling) as the most frequent colours outside every
    # box: a pixel nearer one of them than to any class is no object's.
    bins, counts = np.unique(np.round(np.concatenate(background) / 0.004).astype(int), axis=0, return_counts=True)
    background_centres = bins[np.argsort(counts)[::-1][:8]] * 0.004
    everything = np.vstack([centres, background_centres])
    print("learned %d classes from %d frames: %s" % (len(classes), min(a.train, len(frames)), ", ".join(classes)))

    # Detection: every frame's pixels to their nearest class, boxes from column runs.
    out_rows = 0
    with open(det_path, "w", newline="") as f:
        f.write("frame,class,u,v,w,h,score\n")
        for frame in frames:
            c, bright = chroma(read_image(os.path.join(images, "%06d.png" % frame)))
            height, width = bright.shape
            d = np.linalg.norm(c[:, :, None, :] - everything[None, None, :, :], axis=3)
            nearest = d.argmin(axis=2)
            ok = (d.min(axis=2) < a.max_distance) & (nearest < len(classes))
            for k, cls in enumerate(classes):
                mask = ok & (nearest == k)
                cols = mask.sum(axis=0) > 2
                if not cols.any():
                    continue
                # runs of columns, joined across the image's seam (u wraps at width)
                edges = np.flatnonzero(np.diff(np.concatenate([[0], cols.astype(int), [0]])))
                runs = list(zip(edges[::2], edges[1::2]))
                if len(runs) > 1 and runs[0][0] == 0 and runs[-1][1] == width:
                    runs = [(runs[-1][0], runs[0][1] + width)] + runs[1:-1]
                for first, last in runs:
                    span = np.arange(first, last) % width
                    rows = np.flatnonzero(mask[:, span].any(axis=1))
                    if mask[:, span].sum() < a.min_pixels or len(rows) == 0:
                        continue
                    u = ((first + last - 1) / 2.0) % width
                    v = (rows[0] + rows[-1]) / 2.0
                    f.write("%d,%s,%.2f,%.2f,%.2f,%.2f,1.0\n" % (frame, cls, u / scale, v / scale, (last - first) / scale,
                                                               (rows[-1] - rows[0] + 1) / scale))
                    out_rows += 1
    print("wrote %s: %d boxes in %d frames (the simulator's are in %s)" % (det_path, out_rows, len(frames), simulated))


if __name__ == "__main__":
    main()
