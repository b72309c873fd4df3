# Shared by scripts/bench-vs-r.sh and scripts/bench-mc-vs-r.sh (sourced, not run).
# Needs $dir (a scratch directory).

# best of three of the function named $1: prints "wall cpu" (seconds, CPU = user + system)
# of the run with the least CPU; the machine may be shared, so CPU is the comparable figure
best() {
  local b= bw=
  for _ in 1 2 3; do
    /usr/bin/time -f "%e %U %S" -o "$dir/t" bash -c "$(declare -f "$1"); $1"
    read -r w u s <"$dir/t"
    local c; c=$(echo "$u + $s" | bc -l)
    if [ -z "$b" ] || [ "$(echo "$c < $b" | bc -l)" = 1 ]; then b=$c; bw=$w; fi
  done
  echo "$bw $b"
}
