#!/usr/bin/env bash
# Side-by-side timing (issue 21's speed goal): 100,000 opercular four-bars from a caliper
# table to a CSV of id and KT, by `jawlink run --keys kt` and by the vectorized R a lab
# writes (read.csv, the law of cosines over whole columns, write.csv). Both read the same
# file, both outputs are checked to agree, and each is timed end to end (process start to
# file written), best of three, wall and CPU (user + system). Needs Rscript (Debian: r-base-core); not run by CI.
#
#   scripts/bench-vs-r.sh [ROWS]
set -euo pipefail
cd "$(dirname "$0")/.."
rows=${1:-100000}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
[ -n "${NO_BUILD:-}" ] || cargo build --release -q -p jawlink
jawlink=${JAWLINK:-${CARGO_TARGET_DIR:-target}/release/jawlink}

python3 - "$rows" "$dir/calipers.csv" <<'PY'
import random, sys
rows, path = int(sys.argv[1]), sys.argv[2]
random.seed(21)
with open(path, "w") as f:
    f.write("specimen,suspensorium_length,opercle_length,interopercle_length,lower_jaw_length,diagonal\n")
    for i in range(rows):
        # One size per fish, each length within 0.5 % of its proportion: every row assembles.
        size = random.uniform(0.5, 2.0)
        j = lambda x: x * size * random.uniform(0.995, 1.005)
        f.write(f"F{i},{j(7.309):.4f},{j(4.7918):.4f},{j(6.91):.4f},{j(0.895):.4f},{j(7.2):.4f}\n")
PY

cat > "$dir/kt.R" <<'R'
args <- commandArgs(trailingOnly = TRUE)
d <- read.csv(args[1])
a <- d$suspensorium_length; b <- d$opercle_length; c <- d$interopercle_length
o <- d$lower_jaw_length; D <- d$diagonal
rot <- 5 * pi / 180
theta <- acos((a^2 + b^2 - D^2) / (2 * a * b))
out_angle <- function(theta) {
  Dp <- sqrt(a^2 + b^2 - 2 * a * b * cos(theta))
  acos((a^2 + Dp^2 - b^2) / (2 * a * Dp)) + acos((o^2 + Dp^2 - c^2) / (2 * o * Dp))
}
kt <- abs(out_angle(theta + rot) - out_angle(theta)) / rot
write.csv(data.frame(specimen = d$specimen, kt = kt), args[2], row.names = FALSE)
R

# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
run_jawlink() { "$jawlink" run "$dir/calipers.csv" -m opercular --keys kt -f csv >"$dir/jawlink.csv" 2>/dev/null; }
run_r() { Rscript "$dir/kt.R" "$dir/calipers.csv" "$dir/r.csv"; }

export dir jawlink
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
read -r jw jc < <(best run_jawlink)
read -r rw rc < <(best run_r)
python3 - "$dir/jawlink.csv" "$dir/r.csv" <<'PY'
import csv, sys
j = {r["specimen"]: float(r["kt"]) for r in csv.DictReader(open(sys.argv[1]))}
r = {x["specimen"]: float(x["kt"]) for x in csv.DictReader(open(sys.argv[2]))}
assert j.keys() == r.keys(), "different specimens"
worst = max(abs(j[k] - r[k]) / abs(r[k]) for k in r)
print(f"{len(r)} four-bars; largest relative KT difference jawlink vs R: {worst:.2e}")
assert worst < 1e-6
PY
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "jawlink run --keys kt: ${jw} s wall, ${jc} s CPU"
echo "R (read.csv, law of cosines, write.csv): ${rw} s wall, ${rc} s CPU"
echo "jawlink is $(echo "$rc / $jc" | bc -l | cut -c1-5)x faster in CPU, $(echo "$rw / $jw" | bc -l | cut -c1-5)x in wall time"
