#!/usr/bin/env bash
# The native engine against LIGGGHTS on the same dry scene, in one interleaved run: the built-in
# scene (404 POM spheres) without liquid over its first DURATION seconds (default 0.3), in
# Debian's LIGGGHTS serially (hooke/stiffness, the screen's wires as prisms, `wetdem liggghts`)
# and natively on one thread with the same mesh screen and with the exact wires. Each the best of
# REPEATS runs (default 3), no VTK output, no dumps. LIGGGHTS is timed by its loop times (its
# stepping only), the native runs by their whole command (setup, post-processing and plots
# included), so the ratio understates the native engine's lead. CASE=N takes Table 4 case N
# with its full charge.
# Usage: [CASE=N DURATION=S REPEATS=N] liggghts_inputs/bench_native.sh [WETDEM]
source "$(dirname "$0")/bench_lib.sh" || exit 1
wetdem="$(wetdem_binary "${1:-}")"
repeats="${REPEATS:-3}"

dry=(${CASE:+--case "$CASE"} --set "run.duration=${DURATION:-0.3}" --set moisture.percent=0
    --set output.vtk=false --set output.dump_interval=0)
quietly "$wetdem" screen "${dry[@]}" --set apparatus.natural_geometry=false --write-case "$work/liggghts"
declare -A best
keep_best() { best[$1]="$(smaller "${best[$1]:-}" "$2")"; }
for ((r = 0; r < repeats; r++)); do
    rm -rf "$work/liggghts/post" "$work/liggghts/dump"
    (cd "$work/liggghts" && run_liggghts "$wetdem" in.screen 1 out.txt) \
        || { echo "LIGGGHTS run failed:"; tail -20 "$work/liggghts/out.txt"; exit 1; }
    keep_best liggghts "$(awk '/^Loop time of/ {t += $4} END {print t}' "$work/liggghts/out.txt")"
    for geometry in mesh natural; do
        natural=$([ "$geometry" = natural ] && echo true || echo false)
        rm -rf "$work/native_$geometry"
        start=$(date +%s.%N)
        quietly "$wetdem" screen "${dry[@]}" --set "apparatus.natural_geometry=$natural" --threads 1 \
            --out "$work/native_$geometry"
        keep_best "native_$geometry" "$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')"
    done
done
printf '%-36s %10s %10s\n' "dry, best of $repeats" "seconds" "LIGGGHTS/x"
for run in liggghts native_mesh native_natural; do
    printf '%-36s %10.2f %10.1f\n' "$run" "${best[$run]}" \
        "$(awk -v l="${best[liggghts]}" -v t="${best[$run]}" 'BEGIN {print l / t}')"
done
