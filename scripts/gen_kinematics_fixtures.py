#!/usr/bin/env python3
"""Writes the illustrative frame files of fixtures/kinematics/ (run from the repository root):

    python3 scripts/gen_kinematics_fixtures.py

Two strikes of an oral-jaw four-bar (after Westneat 1990; the link proportions of the
illustrative Cheilinus specimen 1 of fixtures/specimens/oral-cheilinus-chlorourus.toml), made
by turning the lower jaw (the input link) through a depression-and-recovery profile and
solving the loop in closed form each frame, with the whole head moving a little (cranial
elevation, swimming) and seeded Gaussian digitizing noise (0.3 px). They are not
measurements of any fish: they show each format's shape, strike and frame identity.

Outputs (pixels, 100 px per cm): fish1.tps (both strikes, y up, SCALE in cm per pixel),
fish1-s1-dlc.csv (DeepLabCut, strike 1, image y down), fish1-s2.analysis.csv (SLEAP, strike 2,
image y down), fish1-strikes.csv (tidy frame CSV, both strikes, y up);
labeled-data/fish1_s1/CollectedData_jd.csv (DeepLabCut labelled data of strike 1 as
DeepLabCut >= 2.3 writes it: a three-column index `labeled-data,<video>,<image>`, header rows
padded over it, `x`, `y` only, the index-name row pandas writes for a named index, and the
images in a shuffled order) and tank1DLC_resnet50_jawsDec17shuffle1_100000_el.csv (a
multi-animal DeepLabCut video analysis: strike 1 as individual fish_a, the same shifted as
fish_b, and one unique body part `tank_mark` under `single`).

lab-strikes.tps is a strike file in the layout of a published one (181 strikes x 10 tpsDig
records, no SCALE=): four strikes of two species, the records of strike <s> named
<Genus>_<species>_<fish>_<s>_1 ... _9, then _99 (the frame-name gap of the published file),
and one image name with a typo (..._23_12tif.tif); lab-strikes-table.csv gives each strike's
species and scale (pixels per cm) by its name. Its own seed, so the other files stay as they
are. `--study FILE` writes a study-sized file of the same layout (181 strikes) to FILE instead
(not bundled).
"""

import math
import random

# Joints (cm, y up, fish facing left) and the extra landmarks, rigid with a link.
P0 = (5.800, 2.400)  # quadrate_articular: input pivot (lower-jaw joint)
A0 = (4.600, 2.640)  # lower_jaw_maxilla: input-coupler joint
B0 = (4.120, 3.000)  # maxilla_nasal: coupler-output joint
Q0 = (5.200, 3.480)  # nasal_neurocranium: output pivot
NAMES = [
    "quadrate_articular",
    "lower_jaw_maxilla",
    "maxilla_nasal",
    "nasal_neurocranium",
    "lower_jaw_tip",
    "premaxilla_tip",
    "neurocranium_dorsal",
]
PX = 100.0  # pixels per cm
HEIGHT = 600.0  # image height (px) for y-down coordinates


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1])


def rot(v, t):
    c, s = math.cos(t), math.sin(t)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


def norm(v):
    return math.hypot(v[0], v[1])


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def close(a, q, coupler, output, side):
    """The coupler-output joint: circles about a (coupler) and q (output), on `side`."""
    d = sub(q, a)
    dist = norm(d)
    x = (coupler**2 - output**2 + dist**2) / (2 * dist)
    h = math.sqrt(max(coupler**2 - x**2, 0.0))
    u = (d[0] / dist, d[1] / dist)
    perp = (-u[1], u[0])
    return (a[0] + x * u[0] + side * h * perp[0], a[1] + x * u[1] + side * h * perp[1])


COUPLER = norm(sub(B0, A0))
OUTPUT = norm(sub(B0, Q0))
SIDE = 1.0 if cross(sub(Q0, A0), sub(B0, A0)) > 0 else -1.0
# Landmarks rigid with a link, in that link's frame at rest.
TIP0 = add(P0, (sub(A0, P0)[0] * 1.35, sub(A0, P0)[1] * 1.35))  # on the lower jaw
PMX0 = (4.020, 2.920)  # on the maxilla, just anterior of its nasal joint
DORSAL0 = (6.600, 4.300)  # on the neurocranium (ground)


def pose(depression):
    """Landmarks (cm, y up) with the lower jaw depressed by `depression` radians."""
    # Fish facing left: depression turns the lower jaw counterclockwise here.
    a = add(P0, rot(sub(A0, P0), depression))
    b = close(a, Q0, COUPLER, OUTPUT, SIDE)
    tip = add(P0, rot(sub(TIP0, P0), depression))
    turn = math.atan2(cross(sub(A0, B0), sub(a, b)), sum(x * y for x, y in zip(sub(A0, B0), sub(a, b))))
    pmx = add(b, rot(sub(PMX0, B0), turn))
    return [P0, a, b, Q0, tip, pmx, DORSAL0]


def strike(peak_deg, frames, rng):
    """Per frame: landmarks in pixels (y up) after head motion and noise."""
    out = []
    for f in range(frames):
        phase = f / (frames - 1)
        # Depression rises to its peak at 60 % of the strike and partly recovers.
        depression = math.radians(peak_deg) * math.sin(math.pi * min(phase / 0.6, 1.0) / 2) ** 2
        if phase > 0.6:
            depression *= 1.0 - 0.7 * (phase - 0.6) / 0.4
        elevation = math.radians(4.0) * phase  # cranial elevation: the whole head turns
        shift = (-0.15 * f, 0.02 * f)  # swimming forward (left)
        pts = []
        for p in pose(depression):
            p = add(add(rot(sub(p, P0), elevation), P0), shift)
            pts.append((p[0] * PX + rng.gauss(0, 0.3), p[1] * PX + rng.gauss(0, 0.3)))
        out.append(pts)
    return out


def num(v):
    return f"{v:.2f}"


def main():
    rng = random.Random(20261217)
    s1 = strike(28.0, 11, rng)
    s2 = strike(20.0, 9, rng)
    with open("fixtures/kinematics/fish1.tps", "w", newline="\n") as f:
        for label, frames in (("fish1_s1", s1), ("fish1_s2", s2)):
            for i, pts in enumerate(frames):
                f.write(f"LM={len(pts)}\n")
                for x, y in pts:
                    f.write(f"{num(x)} {num(y)}\n")
                f.write(f"IMAGE={label}_{i:04d}.jpg\nID={label}_{i:04d}\nSCALE=0.01\n")
    # DeepLabCut: image y down, likelihoods; one point unsure in frame 3.
    with open("fixtures/kinematics/fish1-s1-dlc.csv", "w", newline="\n") as f:
        scorer = "DLC_resnet50_illustrativeDec17shuffle1_100000"
        f.write("scorer" + ("," + scorer) * (3 * len(NAMES)) + "\n")
        f.write("bodyparts" + "".join(f",{n},{n},{n}" for n in NAMES) + "\n")
        f.write("coords" + ",x,y,likelihood" * len(NAMES) + "\n")
        for i, pts in enumerate(s1):
            cells = [str(i)]
            for k, (x, y) in enumerate(pts):
                p = 0.31 if (i == 3 and NAMES[k] == "premaxilla_tip") else 0.95 + 0.004 * ((i + k) % 10)
                cells += [num(x), num(HEIGHT - y), f"{p:.3f}"]
            f.write(",".join(cells) + "\n")
    # SLEAP analysis CSV: untracked single animal, image y down; one node lost in frame 5.
    with open("fixtures/kinematics/fish1-s2.analysis.csv", "w", newline="\n") as f:
        f.write("track,frame_idx,instance.score" + "".join(f",{n}.x,{n}.y,{n}.score" for n in NAMES) + "\n")
        for i, pts in enumerate(s2):
            cells = ["", str(i), "0.93"]
            for k, (x, y) in enumerate(pts):
                if i == 5 and NAMES[k] == "lower_jaw_tip":
                    cells += ["nan", "nan", "nan"]
                else:
                    cells += [num(x), num(HEIGHT - y), f"{0.9 + 0.01 * ((i * 3 + k) % 9):.2f}"]
            f.write(",".join(cells) + "\n")
    with open("fixtures/kinematics/fish1-strikes.csv", "w", newline="\n") as f:
        f.write("# Illustrative: made by scripts/gen_kinematics_fixtures.py (not a measured fish)\n")
        f.write("strike,frame,landmark,x,y\n")
        for label, frames in (("fish1_s1", s1), ("fish1_s2", s2)):
            for i, pts in enumerate(frames):
                for n, (x, y) in zip(NAMES, pts):
                    f.write(f"{label},{i},{n},{num(x)},{num(y)}\n")
    # DeepLabCut labelled data (>= 2.3): three index columns, index-name row, shuffled images.
    import os

    os.makedirs("fixtures/kinematics/labeled-data/fish1_s1", exist_ok=True)
    with open("fixtures/kinematics/labeled-data/fish1_s1/CollectedData_jd.csv", "w", newline="\n") as f:
        f.write("scorer,," + ",jd" * (2 * len(NAMES)) + "\n")
        f.write("bodyparts,," + "".join(f",{n},{n}" for n in NAMES) + "\n")
        f.write("coords,," + ",x,y" * len(NAMES) + "\n")
        f.write("image,," + "," * (2 * len(NAMES)) + "\n")
        for i in [0, 1, 2, 7, 8, 3, 4, 5, 6, 10, 9]:
            cells = ["labeled-data", "fish1_s1", f"img{i:04d}.png"]
            for x, y in s1[i]:
                cells += [num(x), num(HEIGHT - y)]
            f.write(",".join(cells) + "\n")
    # Multi-animal DeepLabCut video analysis, named as analyze_videos names it.
    scorer = "DLC_resnet50_jawsDec17shuffle1_100000"
    with open(f"fixtures/kinematics/tank1{scorer}_el.csv", "w", newline="\n") as f:
        cols = [(who, n) for who in ("fish_a", "fish_b") for n in NAMES] + [("single", "tank_mark")]
        f.write("scorer" + ("," + scorer) * (3 * len(cols)) + "\n")
        f.write("individuals" + "".join(f",{w},{w},{w}" for w, _ in cols) + "\n")
        f.write("bodyparts" + "".join(f",{n},{n},{n}" for _, n in cols) + "\n")
        f.write("coords" + ",x,y,likelihood" * len(cols) + "\n")
        for i, pts in enumerate(s1):
            cells = [str(i)]
            for who, (dx, dy) in (("fish_a", (0.0, 0.0)), ("fish_b", (150.0, 40.0))):
                for k, (x, y) in enumerate(pts):
                    cells += [num(x + dx), num(HEIGHT - y + dy), f"{0.95 + 0.004 * ((i + k) % 10):.3f}"]
            cells += ["20.00", "580.00", "0.990"]
            f.write(",".join(cells) + "\n")


# (species, fish, strike, peak depression in degrees) of lab-strikes.tps.
LAB = [
    ("Lepomis_gibbosus", "LG01", 12, 24.0),
    ("Lepomis_gibbosus", "LG01", 13, 26.0),
    ("Lepomis_macrochirus", "LM02", 23, 32.0),
    ("Lepomis_macrochirus", "LM02", 24, 30.0),
]


def lab_tps(path, strikes, rng, typo):
    """tpsDig records named as the published strike file names them (pixels, y up)."""
    with open(path, "w", newline="\n") as f:
        for species, fish, number, peak in strikes:
            for i, pts in enumerate(strike(peak, 10, rng)):
                frame = "99" if i == 9 else str(i + 1)
                name = f"{species}_{fish}_{number}_{frame}"
                if (species, fish, number, i) == typo:
                    name = f"{species}_{fish}_{number}_12tif"
                f.write(f"LM={len(pts)}\n")
                for x, y in pts:
                    f.write(f"{num(x)} {num(y)}\n")
                f.write(f"IMAGE=D:\\strikes\\{name}.tif\nID={number * 100 + i}\n")


def lab():
    rng = random.Random(21)
    lab_tps("fixtures/kinematics/lab-strikes.tps", LAB, rng, ("Lepomis_macrochirus", "LM02", 23, 1))
    with open("fixtures/kinematics/lab-strikes-table.csv", "w", newline="\n") as f:
        f.write("strike,species,scale\n")
        for species, fish, number, _ in LAB:
            f.write(f"{species}_{fish}_{number},{species.replace('_', ' ')},{PX:g}\n")


def study(path):
    """181 strikes of 10 records in the published layout, for a look at study size."""
    rng = random.Random(181)
    species = ["Lepomis_gibbosus", "Lepomis_macrochirus", "Micropterus_salmoides"]
    strikes = [(species[k % 3], f"F{k // 6:02d}", k, 18.0 + (k % 7) * 2.0) for k in range(181)]
    lab_tps(path, strikes, rng, (species[23 % 3], f"F{23 // 6:02d}", 23, 1))


if __name__ == "__main__":
    import sys

    if len(sys.argv) == 3 and sys.argv[1] == "--study":
        study(sys.argv[2])
    else:
        main()
        lab()
