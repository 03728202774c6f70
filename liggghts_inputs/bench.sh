#!/usr/bin/env bash
# The cost of liquid bridges in LIGGGHTS, on the small wet scene (wet_box.in), serial, one run
# each: dry hooke/stiffness, LIGGGHTS's built-in cohesion easo/capillary/viscous, and wetdem's
# liquidbridge fix, all holding liquid at 1 % of the solid volume; the fix also without wall
# bridges (wetdem_nowalls) and with easo's physics (wetdem_easolike: no wall bridges, normal
# viscosity only). Prints loop times and the ratios against dry; each is the best of REPEATS
# runs (default 3: shared machines are noisy).
# Usage: [REPEATS=N] liggghts_inputs/bench.sh [STEPS] [WETDEM]   (defaults: 20000, target/release/wetdem)
source "$(dirname "$0")/bench_lib.sh" || exit 1
here="$(cd "$(dirname "$0")" && pwd)"
steps="${1:-20000}"
wetdem="$(wetdem_binary "${2:-}")"

repeats="${REPEATS:-3}"
declare -A seconds
for ((r = 0; r < repeats; r++)); do
    for model in dry easo wetdem wetdem_nowalls wetdem_easolike; do
        mkdir -p "$work/$model"
        # wetdem's liquid_content is a mass percentage: 0.4 % at 2500 kg/m3 is 1 % of the volume.
        (cd "$work/$model" && "$wetdem" liggghts "$here/wet_box.in" -var inputs "$here" -var model "$model" \
            -var steps "$steps" -var dumpevery 100000000 -var liquid 0.4 > out.txt 2>&1) \
            || { echo "$model run failed:"; tail -20 "$work/$model/out.txt"; exit 1; }
        t="$(last_loop_time "$work/$model/out.txt")"
        seconds[$model]="$(smaller "${seconds[$model]:-}" "$t")"
    done
done
printf '%-16s %10s %8s\n' model seconds "x dry"
for model in dry easo wetdem wetdem_nowalls wetdem_easolike; do
    awk -v m="$model" -v t="${seconds[$model]}" -v d="${seconds[dry]}" 'BEGIN {printf "%-16s %10.3f %8.2f\n", m, t, t / d}'
done
