#!/usr/bin/env python3
"""Fits the lift's depth prior (issue 36 §3: the name of the thing) on the corpus' train packs.

Input: bench-3d JSON files over corpus cases (made by `svg360 corpus`), with the rows
no-depth-prior and depth:S (the lift without the prior, its depth x S): per case, the mean
silhouette IoU of views 1-50 at each S, read as a function of log S (piecewise linear between the
rows, flat beyond them).

The table: per word of the train cases' names, the log factor on the whole object's depth that
gives that word's cases the best mean IoU, shrunk toward 0 by n / (n + K); a name takes the mean
of its known words' (depth_prior.cc). K, whether a word must be seen in one or two packs, and
whether size/colour/state words are left out are chosen leave-pack-out on the train packs (each
train pack scored with a table fitted on the others); a word is used only when seen in two train
packs or more (--min-packs).

Also reported, not written: per-shape-prior factors (how much deeper than the rules the train
cases of each prior the cues chose were), alone and under the words. They gain leave-pack-out on
the train packs and lose on the validation packs (docs/corpus.md), so the lift does not use them.
Validation cases, when given, are only reported (each one's IoU estimated from its own rows at the
factor the table gives it), never fitted on.

Writes src/svg360/lift/inflate/depth_prior_table.inc and a JSON report.
"""
import argparse
import json
import math
import statistics
import sys
from collections import defaultdict

# Words that say how big, which colour or in what state a thing is, not what it is.
MODIFIERS = {"small", "large", "big", "tiny", "huge", "medium", "double", "single", "triple", "golden", "gold",
             "wooden", "wood", "metal", "stone", "red", "green", "blue", "yellow", "white", "black", "brown",
             "open", "closed", "broken", "round", "square", "first", "short", "long", "old", "new", "evil",
             "fire", "burnt", "hard", "soft", "light", "dark", "left", "right", "top", "bottom", "half", "full",
             "empty", "variant", "type", "version", "and", "the", "with", "svg", "icon"}
GRID = [math.log(0.25) + i * math.log(8) / 60 for i in range(61)]  # log factors 0.25 .. 2 (kDepthPriorRange)


def table_word(word):
    if word.isdigit() or len(word) < 3:
        return ""
    word = word.lower()
    if len(word) > 3 and word[-1] == "s" and word[-2] not in "sui":
        word = word[:-1]
    return word


def name_words(name):
    """NameWords of depth_prior.cc: split at non-alphanumerics, lower->upper and letter<->digit changes."""
    words, current = [], ""

    def flush():
        if table_word(current):
            words.append(table_word(current))

    for c in name:
        if not (c.isascii() and c.isalnum()):
            flush()
            current = ""
            continue
        if current and ((current[-1].islower() and c.isupper()) or (current[-1].isdigit() != c.isdigit())):
            flush()
            current = ""
        current += c
    flush()
    return words


class Case:
    def __init__(self, model, base_row):
        self.id, self.pack, self.split = model["id"], model["pack"], model["split"]
        self.name = self.id.split("__", 1)[1]
        self.words = name_words(self.name)
        self.shape = model[base_row]["lift"]["shape"]
        self.points = sorted((math.log(float(r.split(":")[1])) if r.startswith("depth:") else 0.0, model[r]["iou"])
                             for r in model if (r == base_row or r.startswith("depth:")) and "iou" in model[r])

    def iou(self, log_factor):
        p = self.points
        if log_factor <= p[0][0]:
            return p[0][1]
        for (x0, y0), (x1, y1) in zip(p, p[1:]):
            if log_factor <= x1:
                return y0 + (y1 - y0) * (log_factor - x0) / (x1 - x0)
        return p[-1][1]


def read_cases(paths, base_row):
    """Cases with the base row (and the shape it recorded) and two or more depth rows, merged by id over the files."""
    models = {}
    for path in paths:
        for m in json.load(open(path))["per_model"]:
            merged = models.setdefault(m["id"], {})
            for key, value in m.items():
                if key not in merged or (key == base_row and "lift" in value):
                    merged[key] = value
    cases = [Case(m, base_row) for m in models.values() if base_row in m and "lift" in m[base_row]]
    return [c for c in cases if len(c.points) >= 3]


def clamp(x):
    return max(GRID[0], min(GRID[-1], x))


def best_offset(cases, base):
    """The grid offset that gives `cases` (each at its base log factor) the best mean IoU."""
    return max(GRID, key=lambda o: sum(c.iou(clamp(base(c) + o)) for c in cases))


def fit(train, config):
    shapes, words = {}, {}
    if config["shapes"]:
        by_shape = defaultdict(list)
        for c in train:
            by_shape[c.shape].append(c)
        shapes = {s: best_offset(cs, lambda c: 0.0) for s, cs in by_shape.items()}
    if config["words"]:
        by_word, packs = defaultdict(list), defaultdict(set)
        for c in train:
            for w in set(c.words):
                by_word[w].append(c)
                packs[w].add(c.pack)
        for w, cs in by_word.items():
            if len(packs[w]) < config["min_packs"] or (config["drop_modifiers"] and w in MODIFIERS):
                continue
            offset = best_offset(cs, lambda c: shapes.get(c.shape, 0.0))
            words[w] = (offset * len(cs) / (len(cs) + config["k"]), len(cs))
    return shapes, words


def predict(shapes, words, case):
    known = [words[w][0] for w in case.words if w in words]
    return clamp(shapes.get(case.shape, 0.0) + (sum(known) / len(known) if known else 0.0))


def mean_iou(cases, shapes, words):
    return statistics.mean(c.iou(predict(shapes, words, c)) for c in cases)


def leave_pack_out(train, config):
    held = []
    for pack in sorted({c.pack for c in train}):
        shapes, words = fit([c for c in train if c.pack != pack], config)
        held += [c.iou(predict(shapes, words, c)) for c in train if c.pack == pack]
    return statistics.mean(held)


def configs():
    yield {"shapes": False, "words": False}
    yield {"shapes": True, "words": False}
    for shapes in (True, False):
        for k in (1, 2, 4, 8):
            for min_packs in (1, 2):
                for drop in (False, True):
                    yield {"shapes": shapes, "words": True, "k": k, "min_packs": min_packs, "drop_modifiers": drop}


def write_table(path, words, config, n_train):
    lines = [f"// Written by scripts/fit-depth-prior.py from {n_train} train cases of the corpus (docs/corpus.md),",
             f"// chosen leave-pack-out: {json.dumps(config, sort_keys=True)}. Log factors.",
             "// Do not edit by hand: `make fit-depth-prior` rewrites it."]
    for w in sorted(words):
        lines.append(f't.word_log_factor["{w}"] = {words[w][0]:.4f};  // {words[w][1]} cases')
    open(path, "w").write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("json", nargs="+", help="bench-3d JSON files of corpus cases (rows no-depth-prior and depth:S)")
    ap.add_argument("--row", default="no-depth-prior", help="the row without the prior (depth x 1)")
    ap.add_argument("--min-packs", type=int, default=2,
                    help="a word is used when seen in this many train packs (1 scores 0.003 better leave-pack-out but "
                         "carries one pack's style: 'fish' from cute_fish_pack cost fish_pack 0.035 IoU; docs/corpus.md)")
    ap.add_argument("--table", default="src/svg360/lift/inflate/depth_prior_table.inc")
    ap.add_argument("--report", default="bench/corpus/depth-prior-fit.json")
    args = ap.parse_args()
    cases = read_cases(args.json, args.row)
    train = [c for c in cases if c.split == "train"]
    validation = [c for c in cases if c.split == "validation"]
    if len(train) < 20:
        sys.exit(f"fit-depth-prior: {len(train)} train cases with depth rows; the fit needs 20 or more")
    tried = []
    for config in configs():
        entry = {"config": config, "train_leave_pack_out_iou": leave_pack_out(train, config)}
        if validation:
            shapes, words = fit(train, config)
            entry["validation_iou_estimate"] = mean_iou(validation, shapes, words)
        tried.append(entry)
        print(json.dumps(entry), file=sys.stderr)
    # What the lift uses: the words alone (no shape factors), each seen in --min-packs packs or more,
    # at the settings that score best leave-pack-out.
    best = max((e for e in tried if not e["config"]["shapes"] and e["config"].get("min_packs", 0) >= args.min_packs),
               key=lambda e: e["train_leave_pack_out_iou"])
    shapes, words = fit(train, best["config"])
    all_shapes, _ = fit(train, {"shapes": True, "words": False})
    report = {"train_cases": len(train), "validation_cases": len(validation), "chosen": best, "words": len(words),
              "shape_factors_not_used": {s: round(math.exp(v), 3) for s, v in all_shapes.items()}, "tried": tried}
    if validation:
        report["validation"] = [{"id": c.id, "shape": c.shape, "words": [w for w in c.words if w in words],
                                 "factor": round(math.exp(predict(shapes, words, c)), 3),
                                 "iou_estimate": round(c.iou(predict(shapes, words, c)), 4), "iou_without": round(c.iou(0), 4)}
                                for c in validation]
    write_table(args.table, words, best["config"], len(train))
    json.dump(report, open(args.report, "w"), indent=1)
    print(json.dumps({k: report[k] for k in ("train_cases", "validation_cases", "chosen", "words", "shape_factors_not_used")}, indent=1))


if __name__ == "__main__":
    main()
