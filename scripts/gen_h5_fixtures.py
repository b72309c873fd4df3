#!/usr/bin/env python3
"""Writes the HDF5 frame files of fixtures/kinematics/ from the CSV fixtures there, with the
tools' own writers (run from the repository root, after scripts/gen_kinematics_fixtures.py):

    pip install pandas tables h5py
    python3 scripts/gen_h5_fixtures.py

Made with Python 3.11.7, pandas 3.1.2, PyTables 3.11.1, h5py 3.16.0 (HDF5 2.0.0), numpy 2.4.6.
The numbers are those of the CSV files (invented, see gen_kinematics_fixtures.py), so
`jawlink kinematics x.h5` must give exactly what `jawlink kinematics x.csv` gives.

DeepLabCut (`analyze_videos` writes `DataFrame.to_hdf(path, "df_with_missing",
format="table", mode="w")`, deeplabcut/pose_estimation_tensorflow/predict_videos.py): the CSV
is read back as DeepLabCut reads its own CSV (`pd.read_csv(header=[0, 1, 2(, 3)],
index_col=0)`) and written with that call, plus zlib compression (`complevel=9`) to keep
the fixtures small (DeepLabCut writes them uncompressed; the reader does not care):
- fish1-s1-dlc.h5 from fish1-s1-dlc.csv (single animal; with PyTables' row index
  `_i_table`, as DeepLabCut's files have);
- tank1DLC_resnet50_jawsDec17shuffle1_100000_el.h5 from the multi-animal CSV of that name
  (`individuals` level; `index=False`: no `_i_table`, as pandas writes when asked).

SLEAP analysis HDF5 (`sleap.info.write_tracking_h5.main` / `write_occupancy_file`): the
matrices are built as `get_occupancy_and_points_matrices` builds them (all frames: frame
`i` is column `i`) and written transposed (column-major, for MATLAB) with gzip level 9:
`tracks` [tracks x 2 x nodes x frames], `track_occupancy` [frames x tracks], `point_scores`
[tracks x nodes x frames], `instance_scores` and `tracking_scores` [tracks x frames],
`node_names` and `track_names` as fixed-length byte strings (`np.bytes_`; an untracked file's
`track_names` is the empty list, which h5py stores as an empty float64 dataset), and the
scalar `labels_path`, `video_path`, `video_ind`, `provenance`:
- fish1-s2.analysis.h5 from fish1-s2.analysis.csv (untracked: one track, no names);
- tank2.analysis.h5 and tank2.analysis.csv: two tracks, `fish_a` (strike 2 as in
  fish1-s2.analysis.csv) and `fish_b` (the same moved by (+150, +40) px, absent in frames
  2 and 3, so its occupancy has a gap), the CSV written as SLEAP's CSV export writes it (one
  row per occupied track and frame).
"""

import csv
import json

import h5py
import numpy as np
import pandas as pd

DIR = "fixtures/kinematics/"


def dlc(csv_name, levels, **kw):
    df = pd.read_csv(DIR + csv_name, header=list(range(levels)), index_col=0)
    h5 = DIR + csv_name[: -len(".csv")] + ".h5"
    df.to_hdf(h5, key="df_with_missing", format="table", mode="w", complevel=9, complib="zlib", **kw)


def read_sleap_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    header = list(rows[0].keys())
    nodes = [h[: -len(".x")] for h in header if h.endswith(".x")]
    return rows, nodes


def write_sleap(h5_path, nodes, tracks, frame_count, rows_by_track):
    """rows_by_track: for each track, {frame: (instance_score, [(x, y, score) per node])}."""
    track_count = max(len(tracks), 1)
    occupancy = np.zeros((track_count, frame_count), dtype=np.uint8)
    locations = np.full((frame_count, len(nodes), 2, track_count), np.nan, dtype=float)
    point_scores = np.full((frame_count, len(nodes), track_count), np.nan, dtype=float)
    instance_scores = np.full((frame_count, track_count), np.nan, dtype=float)
    tracking_scores = np.full((frame_count, track_count), np.nan, dtype=float)
    for t, frames in enumerate(rows_by_track):
        for frame, (score, points) in frames.items():
            occupancy[t, frame] = 1
            for n, (x, y, s) in enumerate(points):
                locations[frame, n, :, t] = (x, y)
                point_scores[frame, n, t] = s
            instance_scores[frame, t] = score
            tracking_scores[frame, t] = 0.0
    data = dict(
        track_names=[np.bytes_(t) for t in tracks],
        node_names=[np.bytes_(n) for n in nodes],
        edge_names=[(np.bytes_(a), np.bytes_(b)) for a, b in zip(nodes, nodes[1:])],
        edge_inds=[(i, i + 1) for i in range(len(nodes) - 1)],
        tracks=locations,
        track_occupancy=occupancy,
        point_scores=point_scores,
        instance_scores=instance_scores,
        tracking_scores=tracking_scores,
        labels_path="None",
        video_path="fish1-s2.mp4",
        video_ind=0,
        provenance=json.dumps({}),
    )
    with h5py.File(h5_path, "w") as f:
        for key, val in data.items():
            if isinstance(val, np.ndarray):
                f.create_dataset(key, data=np.transpose(val), compression="gzip", compression_opts=9)
            else:
                f.create_dataset(key, data=val)


def f(s):
    return float(s) if s not in ("", None) else np.nan


def main():
    dlc("fish1-s1-dlc.csv", 3)
    dlc("tank1DLC_resnet50_jawsDec17shuffle1_100000_el.csv", 4, index=False)

    rows, nodes = read_sleap_csv(DIR + "fish1-s2.analysis.csv")
    frames = {
        int(r["frame_idx"]): (
            f(r["instance.score"]),
            [(f(r[n + ".x"]), f(r[n + ".y"]), f(r[n + ".score"])) for n in nodes],
        )
        for r in rows
    }
    count = max(frames) + 1
    write_sleap(DIR + "fish1-s2.analysis.h5", nodes, [], count, [frames])

    moved = {
        i: (s, [(x + 150.0, y + 40.0, p) for x, y, p in pts])
        for i, (s, pts) in frames.items()
        if i not in (2, 3)
    }
    write_sleap(DIR + "tank2.analysis.h5", nodes, ["fish_a", "fish_b"], count, [frames, moved])
    with open(DIR + "tank2.analysis.csv", "w", newline="") as out:
        w = csv.writer(out, lineterminator="\n")
        w.writerow(
            ["track", "frame_idx", "instance.score"]
            + [f"{n}.{c}" for n in nodes for c in ("x", "y", "score")]
        )
        for i in range(count):
            for name, track in (("fish_a", frames), ("fish_b", moved)):
                if i not in track:
                    continue
                score, pts = track[i]
                w.writerow(
                    [name, i, repr(score)] + [repr(v) for p in pts for v in p]
                )


if __name__ == "__main__":
    main()
