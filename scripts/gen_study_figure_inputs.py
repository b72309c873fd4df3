"""Writes ILLUSTRATIVE study-sized inputs (not measured data, not committed) for looking at
the figures at the scale of real studies (issue 23; docs/cli.md, "Figures"):

- strikes181.csv and table181.csv: 181 strikes of 44 invented species (a tidy frame CSV made
  from fixtures/kinematics/fish1-strikes.csv, each strike scaled, its excursion varied, 7-10
  frames, jittered) and a strike table with `species` and `lake`;
- lakes700.csv: 700 fish in 40 groups (10 lakes x 4 sites; Grubich & Westneat 2006 Table 3
  landmarks, scaled a little per group and jittered), a `Lake` column.

    python3 scripts/gen_study_figure_inputs.py OUT_DIR
    jawlink kinematics OUT_DIR/strikes181.csv --scheme fixtures/kinematics/oral-jaw.toml \\
        --strike-table OUT_DIR/table181.csv --by species --figure-width 175 -o OUT_DIR/k
    jawlink survey OUT_DIR/lakes700.csv -m pharyngeal --by Lake --key kt \\
        --key eb4_rotation_deg --order first --figure-width 85 -o OUT_DIR/s
"""

import csv
import os
import random
import sys


def strikes(out):
    rng = random.Random(7)
    path = "fixtures/kinematics/fish1-strikes.csv"
    rows = list(csv.reader(l for l in open(path) if not l.startswith("#")))
    base = {}
    for s, f, lm, x, y in rows[1:]:
        base.setdefault(s, {}).setdefault(int(f), {})[lm] = (float(x), float(y))
    names = list(base)
    genera = ["Lepomis", "Cichla", "Labrus", "Cheilinus", "Halichoeres", "Thalassoma",
              "Scarus", "Tautoga", "Epibulus", "Oxycheilinus", "Gomphosus"]
    epithets = ["gibbosus", "ocellaris", "bergylta", "undulatus", "bivittatus", "lunare",
                "iseri", "onitis", "insidiator", "digramma", "varius", "macrochirus"]
    species = []
    while len(species) < 44:
        n = f"{rng.choice(genera)} {rng.choice(epithets)}"
        if n not in species:
            species.append(n)
    counts = [5] * 5 + [4] * 39  # 181 strikes
    w = csv.writer(open(os.path.join(out, "strikes181.csv"), "w", newline=""))
    w.writerow(rows[0])
    t = csv.writer(open(os.path.join(out, "table181.csv"), "w", newline=""))
    t.writerow(["strike", "species", "lake"])
    k = 0
    for si, sp in enumerate(species):
        sc, amp = rng.uniform(0.8, 1.25), rng.uniform(0.7, 1.3)
        for j in range(counts[si]):
            b = base[names[k % 2]]
            frames = sorted(b)[: rng.randint(7, len(b))]
            sid = f"{sp.replace(' ', '_')}_{j + 1:02d}"
            ref = b[frames[0]]
            for f in frames:
                for lm, (x, y) in b[f].items():
                    rx, ry = ref[lm]
                    X = (rx + (x - rx) * amp) * sc + rng.gauss(0, 0.6)
                    Y = (ry + (y - ry) * amp) * sc + rng.gauss(0, 0.6)
                    w.writerow([sid, f, lm, f"{X:.2f}", f"{Y:.2f}"])
            t.writerow([sid, sp, f"lake{si % 3}"])
            k += 1


def lakes(out):
    rng = random.Random(3)
    path = "fixtures/reference/grubich-westneat-2006-landmarks.csv"
    rows = [l.strip().split(",") for l in open(path) if l.strip() and not l.startswith("#")][1:]
    fish = {}
    for f, lm, x, y in rows:
        fish.setdefault(f, []).append((lm, float(x), float(y)))
    keys = list(fish)
    names = ["Crystal", "Paxton", "Priest", "Enos", "Emily", "Hadley", "Little Quarry",
             "Kennedy", "Mohun", "Morton"]
    groups = [f"Lake {l} site {k}" for l in names for k in range(1, 5)]
    with open(os.path.join(out, "lakes700.csv"), "w") as o:
        o.write("specimen,Lake,landmark,x,y\n")
        for i in range(700):
            g = groups[i % 40] if i < 600 else groups[rng.randrange(40)]
            s = 1 + 0.004 * groups.index(g)
            for lm, x, y in fish[keys[i % len(keys)]]:
                o.write(f"F{i},{g},{lm},{x * s + rng.gauss(0, 0.03):.3f},"
                        f"{y + rng.gauss(0, 0.03):.3f}\n")


if __name__ == "__main__":
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    strikes(out)
    lakes(out)
