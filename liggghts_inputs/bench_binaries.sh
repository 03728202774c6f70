#!/usr/bin/env bash
# Two wetdem binaries on the same LIGGGHTS case, interleaved: the built-in scene's case over its
# first DURATION seconds (default 0.3, no dumps), REPEATS rounds (default 3) on NP ranks (default 1).
# Prints each run's wall time, then whether the two runs' outputs (every sample and wall file the
# case writes) are byte-identical.
# Usage: [DURATION=S REPEATS=N NP=N] liggghts_inputs/bench_binaries.sh WETDEM_A WETDEM_B
source "$(dirname "$0")/bench_lib.sh" || exit 1
[ $# -eq 2 ] || { echo "usage: $0 WETDEM_A WETDEM_B" >&2; exit 2; }
# One at a time: an array assignment would pass on a failed check of its first binary.
first="$(wetdem_binary "$1")"
second="$(wetdem_binary "$2")"
bins=("$first" "$second")
np="${NP:-1}"
repeats="${REPEATS:-3}"

quietly "${bins[0]}" screen --write-scene "$work/scene.toml"
sed -i -e "s/^duration = .*/duration = ${DURATION:-0.3}/" -e "s/^vtk = .*/vtk = false/" \
    -e "s/^dump_interval = .*/dump_interval = 0.0/" "$work/scene.toml"
quietly "${bins[0]}" screen "$work/scene.toml" --write-case "$work/case"
for ((r = 0; r < repeats; r++)); do
    for k in 0 1; do
        run="$work/run$k"
        rm -rf "$run" && cp -r "$work/case" "$run"
        start=$(date +%s.%N)
        (cd "$run" && run_liggghts "${bins[$k]}" in.screen "$np" log)
        end=$(date +%s.%N)
        printf 'round %d  %s  np %d  %.2f s\n' "$r" "${bins[$k]}" "$np" "$(echo "$end - $start" | bc)"
    done
done
if diff -r -q "$work/run0/post" "$work/run1/post" > /dev/null; then
    echo "outputs byte-identical ($(find "$work/run0/post" -type f | wc -l) files)"
else
    echo "outputs differ:"
    diff -r -q "$work/run0/post" "$work/run1/post" | head
fi
