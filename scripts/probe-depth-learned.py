#!/usr/bin/env python3
"""Probes whether a learned model picks a better whole-object depth than the rules (issue 36 §3).

A check, not a fit the lift uses. Each corpus case's front (its true view 0, views/000.png, which
the drawing reproduces at alpha IoU 0.99) cropped to its box, padded square and shrunk to 64 px
(RGBA), with the shape prior the rules chose (round, extrude, revolve, inflate) and whether they
read it as a profile. Targets: the case's mean IoU over views 1-50 at each of the five depth rows
(depth:0.5, depth:0.71, no-depth-prior, depth:1.41, depth:2, as bench-3d scores them). A model
picks one row per case; its score is the IoU of that row.

- per-shape constant: the best row of the other packs' cases of the same prior;
- kNN: the mean IoU curve of the k nearest train cases (16 x 16 RGBA + the prior) picks the row;
- CNN (needs python3-torch): four strided 3 x 3 convolutions, global pooling, five logits, trained
  to maximise the expected IoU under their softmax (horizontal flips as augmentation).

Fitted leave-pack-out on the train packs (each pack predicted by a fit on the others) and once on
all of them for the validation packs, never fitted on.

Input: bench-3d JSON of the train and the validation cases with the five rows (`svg360 bench-3d
DIR --rows depth:0.5 --rows depth:0.71 --rows no-depth-prior --rows depth:1.41 --rows depth:2`)
and the folders holding the cases. Prints one line per model.
"""
import argparse
import json
import os

import numpy as np
from PIL import Image

ROWS = ["depth:0.5", "depth:0.71", "no-depth-prior", "depth:1.41", "depth:2"]
SHAPES = ["round", "extrude", "revolve", "inflate"]


def load_cases(bench_json, case_dir):
    """Front images (N, 4, 64, 64), row IoUs (N, 5), prior one-hot + profile flag (N, 5), packs."""
    images, ious, priors, packs = [], [], [], []
    for m in json.load(open(bench_json))["per_model"]:
        rgba = np.asarray(Image.open(os.path.join(case_dir, m["id"], "views", "000.png")).convert("RGBA"))
        ys, xs = np.nonzero(rgba[..., 3] > 0)
        crop = rgba[ys.min():ys.max() + 1, xs.min():xs.max() + 1]
        side = max(crop.shape[:2])
        square = np.zeros((side, side, 4), np.uint8)
        oy, ox = (side - crop.shape[0]) // 2, (side - crop.shape[1]) // 2
        square[oy:oy + crop.shape[0], ox:ox + crop.shape[1]] = crop
        small = np.asarray(Image.fromarray(square).resize((64, 64), Image.BOX), np.float32) / 255
        images.append(small.transpose(2, 0, 1))
        ious.append([m[r]["iou"] for r in ROWS])
        lift = m["no-depth-prior"]["lift"]
        prior = np.zeros(5, np.float32)
        prior[SHAPES.index(lift["shape"])] = 1
        prior[4] = float("a profile" in lift.get("shape_reason", ""))
        priors.append(prior)
        packs.append(m["pack"])
    return np.array(images), np.array(ious, np.float32), np.array(priors), np.array(packs)


def per_shape_constant(train, test):
    picks = []
    for prior in test[2]:
        same = (train[2][:, :4] == prior[:4]).all(1)
        picks.append(int(train[1][same].mean(0).argmax()) if same.any() else 2)
    return np.array(picks)


def knn(train, test, k):
    def features(d):
        n = len(d[0])
        return np.concatenate([d[0].reshape(n, 4, 16, 4, 16, 4).mean((3, 5)).reshape(n, -1), 3 * d[2]], 1)
    a, b = features(train), features(test)
    return np.array([int(train[1][np.argsort(((a - f) ** 2).sum(1))[:k]].mean(0).argmax()) for f in b])


def cnn(train, test, epochs):
    import torch
    import torch.nn as nn
    torch.set_num_threads(1)

    def planes(d):
        extra = np.broadcast_to(d[2][:, :, None, None], (len(d[2]), 5, 64, 64))
        return torch.tensor(np.concatenate([d[0], extra], 1), dtype=torch.float32)
    torch.manual_seed(0)
    w = 16
    net = nn.Sequential(nn.Conv2d(9, w, 3, 2, 1), nn.ReLU(), nn.Conv2d(w, 2 * w, 3, 2, 1), nn.ReLU(),
                        nn.Conv2d(2 * w, 4 * w, 3, 2, 1), nn.ReLU(), nn.Conv2d(4 * w, 4 * w, 3, 2, 1), nn.ReLU(),
                        nn.AdaptiveAvgPool2d(1), nn.Flatten(), nn.Dropout(0.3), nn.Linear(4 * w, 5))
    opt = torch.optim.Adam(net.parameters(), 2e-3, weight_decay=1e-4)
    x_train, gain = planes(train), torch.tensor(train[1] - train[1].mean(1, keepdims=True))
    for epoch in range(epochs):
        order = torch.randperm(len(x_train))
        for start in range(0, len(order), 32):
            batch = order[start:start + 32]
            x = x_train[batch] if epoch % 2 == 0 else torch.flip(x_train[batch], [3])
            loss = -(torch.softmax(net(x), 1) * gain[batch]).sum(1).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    net.eval()
    with torch.no_grad():
        return net(planes(test)).argmax(1).numpy()


def subset(d, mask):
    return tuple(x[mask] for x in d)


def score(d, picks):
    return float(d[1][np.arange(len(picks)), picks].mean())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--train", nargs=2, metavar=("JSON", "CASES"), required=True)
    ap.add_argument("--val", nargs=2, metavar=("JSON", "CASES"), required=True)
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--no-cnn", action="store_true")
    args = ap.parse_args()
    train, val = load_cases(*args.train), load_cases(*args.val)
    models = [("per-shape constant", per_shape_constant)] + [
        ("kNN k=%d" % k, lambda a, b, k=k: knn(a, b, k)) for k in (10, 20, 40)]
    if not args.no_cnn:
        models.append(("CNN %d epochs" % args.epochs, lambda a, b: cnn(a, b, args.epochs)))
    print("train: rules %.4f, best row per case %.4f | validation: rules %.4f, best row per case %.4f"
          % (train[1][:, 2].mean(), train[1].max(1).mean(), val[1][:, 2].mean(), val[1].max(1).mean()))
    for name, model in models:
        picks = np.zeros(len(train[1]), int)
        for pack in sorted(set(train[3])):
            held = train[3] == pack
            picks[held] = model(subset(train, ~held), subset(train, held))
        print("%-20s train leave-pack-out %.4f | validation %.4f" % (name, score(train, picks), score(val, model(train, val))))


if __name__ == "__main__":
    main()
