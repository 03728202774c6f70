#!/usr/bin/env bash
# The liquidbridge fix against dry LIGGGHTS on a screened bed: STEPS steps (default 3000) from a
# restart file of a wet screening run (a case written by `wetdem screen --engine liggghts`, run
# past its release: restart/screen.STEP.restart), wet as the case has it and dry (the same input
# without the fix), with each wetdem binary given for the wet runs, interleaved, REPEATS rounds
# (default 5) on NP ranks (default 1 and 2). Prints every run's loop time and the medians.
# With two binaries it also says whether their wet runs wrote byte-identical dumps (every atom's
# position, velocity, spin and liquid every 250 steps).
# Usage: [STEPS=N REPEATS=N NP="1 2"] liggghts_inputs/bench_restart.sh CASE_DIR RESTART_STEP WETDEM [WETDEM_B]
source "$(dirname "$0")/bench_lib.sh" || exit 1
[ $# -ge 3 ] || { echo "usage: $0 CASE_DIR RESTART_STEP WETDEM [WETDEM_B]" >&2; exit 2; }
case_dir="$(realpath "$1")"
restart="$case_dir/restart/screen.$2.restart"
[ -f "$case_dir/in.resume" ] && [ -f "$restart" ] || { echo "no $case_dir/in.resume or $restart" >&2; exit 1; }
shift 2
bins=()
for b in "$@"; do bins+=("$(wetdem_binary "$b")"); done
steps="${STEPS:-3000}"
repeats="${REPEATS:-5}"
nps="${NP:-1 2}"

mkdir -p "$work/case/restart"
cp -r "$case_dir/stl" "$work/case/"
cp "$restart" "$work/case/restart/"
# in.resume up to its screening loop, without its dumps; then the restart's sample, its passed
# spheres deleted, and the steps timed.
awk '/^# The sample of the restart again/ {exit} {print}' "$case_dir/in.resume" | grep -v '^dump' > "$work/case/in.wet"
columns=$(printf ' %%.17g%.0s' $(seq 11))
cat >> "$work/case/in.wet" <<EOF
run 0
delete_atoms region gone compress no
dump check all custom 250 check/check_*.txt id x y z vx vy vz omegax omegay omegaz f_wet[1] f_wet[5]
dump_modify check sort id format "%d$columns"
run $steps
EOF
# Dry: no fix (its command with every continuation line), no outputs of it.
sed -e '/^fix wet all liquidbridge/{:more' -e '/&$/{N;b more' -e '}' -e 'd' -e '}' -e 's/ f_wet\[[0-9]\]//g' -e '/^dump/d' "$work/case/in.wet" > "$work/case/in.dry"

models=(dry)
for k in "${!bins[@]}"; do models+=("wet$k"); done
declare -A times
for ((r = 0; r < repeats; r++)); do
    for model in "${models[@]}"; do
        for np in $nps; do
            run="$work/$model-np$np"
            rm -rf "$run" && cp -r "$work/case" "$run" && mkdir "$run/check"
            if [ "$model" = dry ]; then bin="${bins[0]}" input=in.dry; else bin="${bins[${model#wet}]}" input=in.wet; fi
            (cd "$run" && run_liggghts "$bin" "$input" "$np" log) || { echo "$model np $np failed:"; tail -20 "$run/log"; exit 1; }
            t=$(last_loop_time "$run/log")
            times[$model-np$np]+="$t "
            echo "round $((r + 1)) $model np $np: $t s"
        done
    done
done
atoms=$(awk '/^Loop time of/ {for (i = 2; i <= NF; i++) if ($i ~ /^atoms/) n = $(i - 1)} END {print n}' "$work/dry-np${nps%% *}/log" 2>/dev/null || true)
echo "$steps steps from $(basename "$restart") ($atoms atoms), median of $repeats:"
for np in $nps; do
    dry=$(median ${times[dry-np$np]})
    for model in "${models[@]}"; do
        m=$(median ${times[$model-np$np]})
        label="$model"
        [ "$model" != dry ] && label="${bins[${model#wet}]}"
        awk -v l="$label" -v np="$np" -v m="$m" -v d="$dry" 'BEGIN {printf "  np %s %-50s %8.2f s %6.2fx dry\n", np, l, m, m / d}'
    done
done
if [ ${#bins[@]} -eq 2 ]; then
    for np in $nps; do
        if diff -rq "$work/wet0-np$np/check" "$work/wet1-np$np/check" > /dev/null; then
            echo "np $np: the two binaries' dumps are byte-identical"
        else
            echo "np $np: the two binaries' dumps differ"
        fi
    done
fi
