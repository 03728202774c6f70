#!/usr/bin/env bash
# Run time of the native engine on a full-charge Table 4 case over the window that issue 10's
# target names (the charge's fall and the first 0.45 s after the release, i.e. t = 0 to 0.8 s),
# for one or more wetdem binaries, interleaved round by round so that the machine's drift hits
# all of them alike. Prints one line per run (binary, round, seconds, particle-steps/s) and, for
# binaries that report it, the time by phase.
# Usage: [CASE=2] [DURATION=0.8] [THREADS=2] [ROUNDS=3] validation/performance.sh BIN [BIN...]
# Run it alone on the machine: a concurrent build or test slows it several times.
set -euo pipefail
case="${CASE:-2}" duration="${DURATION:-0.8}" threads="${THREADS:-2}" rounds="${ROUNDS:-3}"
[ $# -ge 1 ] || { echo "usage: $0 BIN [BIN...]" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$1" screen --case "$case" --write-scene "$work/full.toml" > /dev/null
sed -e "s/^duration = .*/duration = $duration/" -e 's/^vtk = true/vtk = false/' \
    "$work/full.toml" > "$work/scene.toml"
printf '%-40s %5s %9s %18s\n' binary round seconds particle-steps/s
for ((r = 1; r <= rounds; r++)); do
    for bin in "$@"; do
        out="$work/run"
        rm -rf "$out"
        "$bin" screen "$work/scene.toml" --threads "$threads" --out "$out" > /dev/null 2>&1
        awk -v b="$bin" -v r="$r" '/^run time:/ {sub(",", "", $3); sub(",", "", $5);
            printf "%-40s %5d %9s %18s\n", b, r, $3, $5}' "$out/summary.txt"
        sed -n '/^time by phase/,$p' "$out/summary.txt" | sed 's/^/    /'
    done
done
