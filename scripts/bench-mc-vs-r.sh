#!/usr/bin/env bash
# Side-by-side timing (issue 22's Monte Carlo speed goal): 1,000 replicates of digitization
# error through 700 four-landmark opercular four-bars, from a tidy landmark CSV to a CSV of
# per-specimen KT SD and 95 % quantiles, by `jawlink run --digitization-error --keys kt` and
# by the vectorized R a lab writes (read.csv, rnorm over all replicates at once, the law of
# cosines over whole matrices, apply() for each specimen's sd and quantiles, write.csv).
# Both read the same file; their estimates are checked to agree and their SDs to agree
# statistically (different random numbers). Each is timed end to end (process start to file
# written), best of three, wall and CPU (user + system: the machine may be shared, so CPU is
# the comparable figure). Needs Rscript (Debian: r-base-core); not run by CI.
#
#   scripts/bench-mc-vs-r.sh [SPECIMENS] [REPLICATES]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-700}
reps=${2:-1000}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
[ -n "${NO_BUILD:-}" ] || cargo build --release -q -p jawlink
jawlink=${JAWLINK:-${CARGO_TARGET_DIR:-target}/release/jawlink}
sd=0.02
export dir jawlink reps sd

python3 - "$n" "$dir/landmarks.csv" <<'PY'
import math, random, sys
n, path = int(sys.argv[1]), sys.argv[2]
random.seed(22)
with open(path, "w") as f:
    f.write("specimen,landmark,x,y\n")
    for i in range(n):
        # The published test example's proportions (Thompson et al. 2017) at sizes from 0.5
        # to 2 times, each length within 0.5 % of its proportion, drawn as landmarks.
        size = random.uniform(0.5, 2.0)
        j = lambda x: x * size * random.uniform(0.995, 1.005)
        a, b, c, o, d = j(7.309), j(4.7918), j(6.91), j(0.895), j(7.2)
        th = math.acos((a * a + b * b - d * d) / (2 * a * b))
        p1, p4 = (0.0, 0.0), (a, 0.0)
        p2 = (b * math.cos(th), b * math.sin(th))
        # p3: on the circles of radius c about p2 and o about p4, on the far side of the
        # diagonal p2-p4 from p1 (the open quadrilateral).
        dx, dy = p4[0] - p2[0], p4[1] - p2[1]
        along = (c * c - o * o + d * d) / (2 * d)
        h = math.sqrt(max(c * c - along * along, 0.0))
        ux, uy = dx / d, dy / d
        p3 = (p2[0] + along * ux - h * uy, p2[1] + along * uy + h * ux)
        x0, y0 = 100.0 + 3.0 * i % 50, 200.0
        for name, (x, y) in zip(("opercle_hyomandibula", "opercle_interopercle",
                                 "interopercle_retroarticular", "quadrate_articular"),
                                (p1, p2, p3, p4)):
            f.write(f"F{i},{name},{x0 + x:.5f},{y0 + y:.5f}\n")
PY

cat > "$dir/mc.R" <<'R'
args <- commandArgs(trailingOnly = TRUE)
d <- read.csv(args[1])
reps <- as.integer(args[3]); sd <- as.numeric(args[4])
w <- reshape(d, idvar = "specimen", timevar = "landmark", direction = "wide")
lm <- c("opercle_hyomandibula", "opercle_interopercle", "interopercle_retroarticular",
        "quadrate_articular")
n <- nrow(w)
X <- sapply(lm, function(l) w[[paste0("x.", l)]]); Y <- sapply(lm, function(l) w[[paste0("y.", l)]])
# every replicate at once: n x reps matrices per coordinate
px <- lapply(1:4, function(k) matrix(X[, k], n, reps) + matrix(rnorm(n * reps, 0, sd), n, reps))
py <- lapply(1:4, function(k) matrix(Y[, k], n, reps) + matrix(rnorm(n * reps, 0, sd), n, reps))
len <- function(i, k) sqrt((px[[i]] - px[[k]])^2 + (py[[i]] - py[[k]])^2)
kt_of <- function(a, b, c, o, D) {
  rot <- 5 * pi / 180
  theta <- acos((a^2 + b^2 - D^2) / (2 * a * b))
  out_angle <- function(theta) {
    Dp <- sqrt(a^2 + b^2 - 2 * a * b * cos(theta))
    acos((a^2 + Dp^2 - b^2) / (2 * a * Dp)) + acos((o^2 + Dp^2 - c^2) / (2 * o * Dp))
  }
  abs(out_angle(theta + rot) - out_angle(theta)) / rot
}
kt <- kt_of(len(1, 4), len(1, 2), len(2, 3), len(3, 4), len(2, 4))
lx <- function(i, k) sqrt((X[, i] - X[, k])^2 + (Y[, i] - Y[, k])^2)
est <- kt_of(lx(1, 4), lx(1, 2), lx(2, 3), lx(3, 4), lx(2, 4))
q <- apply(kt, 1, quantile, probs = c(0.025, 0.975), na.rm = TRUE)
write.csv(data.frame(specimen = w$specimen, estimate = est, mean = rowMeans(kt, na.rm = TRUE),
                     sd = apply(kt, 1, sd, na.rm = TRUE), q025 = q[1, ], q975 = q[2, ]),
          args[2], row.names = FALSE)
R

# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
run_jawlink() {
  "$jawlink" run "$dir/landmarks.csv" -m opercular --keys kt --digitization-error "$sd" \
    --replicates "$reps" --no-steps -o "$dir/out" -f csv >/dev/null 2>"$dir/jawlink.err"
}
run_r() { Rscript "$dir/mc.R" "$dir/landmarks.csv" "$dir/r.csv" "$reps" "$sd"; }

echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
read -r jw jc < <(best run_jawlink)
read -r rw rc < <(best run_r)
python3 - "$dir/out/uncertainty.csv" "$dir/r.csv" <<'PY'
import csv, statistics, sys
j = {r["specimen"]: r for r in csv.DictReader(open(sys.argv[1])) if r["key"] == "kt"}
r = {x["specimen"]: x for x in csv.DictReader(open(sys.argv[2]))}
assert j.keys() == r.keys(), "different specimens"
worst = max(abs(float(j[k]["estimate"]) - float(r[k]["estimate"])) / float(r[k]["estimate"]) for k in r)
ratio = statistics.median(float(j[k]["sd"]) / float(r[k]["sd"]) for k in r)
print(f"{len(r)} four-bars x {j[next(iter(j))]['n_ok']} replicates; largest relative KT "
      f"estimate difference jawlink vs R: {worst:.2e}; median SD ratio jawlink/R: {ratio:.3f}")
assert worst < 1e-4 and 0.9 < ratio < 1.1
PY
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "jawlink run --digitization-error --keys kt: ${jw} s wall, ${jc} s CPU"
echo "R (rnorm over all replicates, law of cosines, sd and quantiles): ${rw} s wall, ${rc} s CPU"
echo "jawlink is $(echo "$rc / $jc" | bc -l | cut -c1-5)x faster in CPU, $(echo "$rw / $jw" | bc -l | cut -c1-5)x in wall time"
