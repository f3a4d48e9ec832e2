#!/usr/bin/env python3
"""Chooses one lift setting among several bench-3d runs, leave-pack-out on the corpus' train packs.

Issue 36 §2: every parameter is fitted leave-pack-out (each train pack scored with the value the
other packs prefer) or on the train split, and the validation packs are only reported. Each run
is a bench-3d JSON (row `default`) of the same train cases under one value of the setting, e.g.

    for a in 0.4 0.7 1.0; do
      svg360 bench-3d build/corpus-train --rows default --base-flags "--max-side-area $a" \\
          --report '' --sheets '' --json train-$a.json
    done
    python3 scripts/choose-leave-pack-out.py 0.4=train-0.4.json 0.7=train-0.7.json 1.0=train-1.0.json \\
        --shape round --val 0.4=val-0.4.json 1.0=val-1.0.json

`--shape P` keeps the cases to which the first run's lift gave shape prior P (the cases the
setting acts on). Prints, per train pack, the value the other packs choose and its score held out;
the leave-pack-out mean; the value the whole train split chooses; and each validation run's mean
IoU and colour, overall and per pack (never used to choose).
"""
import argparse
import json
import statistics
import sys


def load(items, shape=None, keep=None):
    """{label: {case id: (pack, iou, colour)}} from LABEL=FILE items."""
    runs = {}
    for item in items:
        label, _, path = item.partition("=")
        if not path:
            sys.exit(f"choose-leave-pack-out: '{item}' is not LABEL=FILE")
        with open(path) as f:
            models = json.load(f)["per_model"]
        runs[label] = {m["id"]: (m["pack"], m["default"]["iou"], m["default"]["color"], m["default"]["lift"]["shape"])
                       for m in models if "default" in m}
    if not runs:
        return runs
    first = next(iter(runs.values()))
    ids = set.intersection(*(set(r) for r in runs.values()))
    if shape:
        ids = {i for i in ids if first[i][3] == shape}
    if keep is not None:
        ids &= keep
    return {label: {i: r[i] for i in ids} for label, r in runs.items()}


def mean(run, ids, field=1):
    return statistics.mean(run[i][field] for i in ids) if ids else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("train", nargs="+", help="LABEL=bench-3d JSON over the train cases, one per value")
    parser.add_argument("--val", nargs="*", default=[], help="LABEL=bench-3d JSON over the validation cases (reported only)")
    parser.add_argument("--shape", help="keep only the cases the first run lifted with this shape prior")
    args = parser.parse_args()
    train = load(args.train, args.shape)
    labels = list(train)
    ids = sorted(next(iter(train.values())))
    if not ids:
        sys.exit("choose-leave-pack-out: no train case common to every run")
    pack_of = {i: train[labels[0]][i][0] for i in ids}
    print(f"{len(ids)} train cases; mean IoU per value: " + "  ".join(f"{l} {mean(train[l], ids):.4f}" for l in labels))
    held_out = []
    for pack in sorted(set(pack_of.values())):
        rest = [i for i in ids if pack_of[i] != pack]
        held = [i for i in ids if pack_of[i] == pack]
        best = max(labels, key=lambda l: mean(train[l], rest))
        held_out += [train[best][i][1] for i in held]
        print(f"  {pack:<32} {len(held):3d} cases: the others choose {best:<8} held out {mean(train[best], held):.4f}"
              f" ({labels[0]}: {mean(train[labels[0]], held):.4f})")
    print(f"leave-pack-out {statistics.mean(held_out):.4f} against {mean(train[labels[0]], ids):.4f} for {labels[0]}")
    print("the whole train split chooses", max(labels, key=lambda l: mean(train[l], ids)))
    val = load(args.val, args.shape)
    for label, run in val.items():
        vids = sorted(run)
        packs = sorted({run[i][0] for i in vids})
        per_pack = " ".join(f"{p} {mean(run, [i for i in vids if run[i][0] == p]):.3f}" for p in packs)
        print(f"validation {label:<8} {len(vids)} cases IoU {mean(run, vids):.4f} colour {mean(run, vids, 2):.4f} | {per_pack}")


if __name__ == "__main__":
    main()
