#!/usr/bin/env python3
"""Probes whether the drawing's pixels say how deep its object is (issue 36 §3, a learned prior).

A check, not a fit the lift uses: every corpus case's drawing (input.svg) rendered at 32 px (RGBA,
premultiplied colour, plus its box's height, width, fill and aspect), projected on the train
cases' first principal components, and a ridge regression from those to the log factor on the
whole depth that gives the case its best mean IoU (read from bench-3d rows, as
fit-depth-prior.py reads them). Fitted leave-pack-out on the train packs (each pack predicted by
a fit on the others) and once on all of them for the validation packs, whose IoU at the predicted
factor is estimated from their own rows, never fitted on. `--centred` takes the fit's mean
prediction away (only the ranking between drawings, not the packs' mean depth).

Input: bench-3d JSON of train and validation corpus cases with the row without the prior
(`--train-row`, `--val-row`) and depth:S rows; the corpus folders holding the cases (CASE/input.svg).
rsvg-convert must be on PATH. Prints one line per setting.
"""
import argparse
import importlib.util
import os
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("fit_depth_prior", os.path.join(HERE, "fit-depth-prior.py"))
fit_depth_prior = importlib.util.module_from_spec(spec)
spec.loader.exec_module(fit_depth_prior)
SIZE = 32


def drawing_features(svg, scratch):
    png = os.path.join(scratch, "d.png")
    subprocess.run(["rsvg-convert", "-w", str(SIZE), "-h", str(SIZE), svg, "-o", png], check=True)
    image = np.asarray(Image.open(png).convert("RGBA"), dtype=np.float64) / 255.0
    alpha = image[..., 3:]
    ys, xs = np.nonzero(alpha[..., 0] > 0.5)
    h = (ys.max() - ys.min() + 1) / SIZE if len(ys) else 0.0
    w = (xs.max() - xs.min() + 1) / SIZE if len(xs) else 0.0
    return np.concatenate([alpha.ravel(), (image[..., :3] * alpha).ravel(), [h, w, alpha.mean(), w / h if h else 1.0]])


def find_svg(case_id, folders):
    for folder in folders:
        path = os.path.join(folder, case_id, "input.svg")
        if os.path.exists(path):
            return path
    sys.exit(f"probe-depth-from-pixels: no {case_id}/input.svg under {', '.join(folders)}")


def ridge(a, y, lam):
    a1 = np.hstack([a, np.ones((len(a), 1))])
    return np.linalg.solve(a1.T @ a1 + lam * np.eye(a1.shape[1]), a1.T @ y)


def apply(w, a):
    return np.hstack([a, np.ones((len(a), 1))]) @ w


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--train", nargs="+", required=True, help="bench-3d JSON of train cases")
    ap.add_argument("--val", nargs="+", required=True, help="bench-3d JSON of validation cases")
    ap.add_argument("--train-row", default="no-depth-prior")
    ap.add_argument("--val-row", default="no-depth-prior")
    ap.add_argument("--cases", nargs="+", required=True, help="corpus folders holding the cases")
    ap.add_argument("--components", type=int, default=64)
    args = ap.parse_args()
    train = fit_depth_prior.read_cases(args.train, args.train_row)
    val = fit_depth_prior.read_cases(args.val, args.val_row)
    with tempfile.TemporaryDirectory() as scratch:
        x = np.stack([drawing_features(find_svg(c.id, args.cases), scratch) for c in train])
        xv = np.stack([drawing_features(find_svg(c.id, args.cases), scratch) for c in val])
    grid = fit_depth_prior.GRID
    best = np.array([max(grid, key=c.iou) for c in train])
    packs = np.array([c.pack for c in train])
    mean, scale = x.mean(0), x.std(0) + 1e-3
    basis = np.linalg.svd((x - mean) / scale, full_matrices=False)[2][: args.components].T
    project = lambda f: ((f - mean) / scale) @ basis  # noqa: E731
    xp, xvp = project(x), project(xv)
    clamp = lambda v: np.clip(v, grid[0], grid[-1])  # noqa: E731
    score = lambda cases, logs: float(np.mean([c.iou(l) for c, l in zip(cases, logs)]))  # noqa: E731
    print(f"{len(train)} train cases in {len(set(packs))} packs, {len(val)} validation cases")
    print(f"today's rules: train {score(train, [0.0] * len(train)):.4f}, validation {score(val, [0.0] * len(val)):.4f}")
    print(f"each case at its best factor: train {np.mean([c.iou(b) for c, b in zip(train, best)]):.4f}, "
          f"validation {np.mean([max(c.iou(g) for g in grid) for c in val]):.4f}")
    for lam in (10.0, 100.0, 1000.0, 10000.0):
        for centred in (False, True):
            lpo = np.zeros(len(train))
            for pack in sorted(set(packs)):
                held = packs == pack
                w = ridge(xp[~held], best[~held], lam)
                lpo[held] = apply(w, xp[held]) - (apply(w, xp[~held]).mean() if centred else 0.0)
            w = ridge(xp, best, lam)
            pv = apply(w, xvp) - (apply(w, xp).mean() if centred else 0.0)
            corr = np.corrcoef(lpo, best)[0, 1]
            print(f"ridge {lam:g}{' centred' if centred else ''}: train leave-pack-out {score(train, clamp(lpo)):.4f} "
                  f"(correlation with the best factor {corr:.2f}), validation {score(val, clamp(pv)):.4f}")


if __name__ == "__main__":
    main()
