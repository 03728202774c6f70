#!/usr/bin/env bash
# The cost of liquid bridges in LIGGGHTS on the screening scene: the built-in scene's LIGGGHTS
# case (404 POM spheres, the apparatus as 7 meshes, the screen's wires as prisms) over its first
# DURATION seconds (default 0.3: the charge falls, spreads and settles on the vibrating screen), dry
# (hooke/stiffness), with LIGGGHTS's cohesion easo/capillary/viscous and with wetdem's liquidbridge
# fix, interleaved, each the best of REPEATS runs (default 3) on NP ranks (default 1). Prints the
# loop time of the whole run and of the settled bed (from BED seconds on, default 0.2) and
# their ratios against dry. CASE=N takes Table 4 case N with its full charge instead (wet at its
# moisture, or 5 % for a dry case; easo always at 5 %), e.g. CASE=2 DURATION=0.4 BED=0.35: the charge's fall onto the
# feed bin's plate, the release at 0.35 s and the first 0.05 s of screening.
# Usage: [CASE=N DURATION=S BED=S REPEATS=N NP=N] liggghts_inputs/bench_screen.sh [WETDEM]
source "$(dirname "$0")/bench_lib.sh" || exit 1
wetdem="$(wetdem_binary "${1:-}")"
seconds="${DURATION:-0.3}"
bed="${BED:-0.2}"
repeats="${REPEATS:-3}"
np="${NP:-1}"

quietly "$wetdem" screen ${CASE:+--case "$CASE"} --write-scene "$work/scene.toml"
wet=$(awk -F' = ' '$1 == "percent" {printf "%.1f", ($2 + 0 > 0) ? $2 : 5}' "$work/scene.toml")
for moisture in $wet 0.0; do
    sed -e "s/^duration = .*/duration = $seconds/" -e "s/^natural_geometry = .*/natural_geometry = false/" \
        -e "s/^vtk = .*/vtk = false/" -e "s/^dump_interval = .*/dump_interval = 0.0/" \
        -e "s/^percent = .*/percent = $moisture/" "$work/scene.toml" > "$work/m$moisture.toml"
    quietly "$wetdem" screen "$work/m$moisture.toml" --write-case "$work/case_m$moisture"
done
cp -r "$work/case_m0.0" "$work/case_dry"
cp -r "$work/case_m$wet" "$work/case_wetdem"
# easo: the dry case with LIGGGHTS's own liquid bridges, at the scene's liquid (5 % of the
# spheres' mass is 5 x 1369 / 998 = 6.9 % of their volume), its contact angles and viscosity;
# bridges form at contact and rupture at 1.1 times the contact distance, walls stay dry.
cp -r "$work/case_m0.0" "$work/case_easo"
types=$(awk '/atom types/ {print $1}' "$work/case_easo/start.data")
angles=$(awk -v n="$types" 'BEGIN {for (i = 1; i < n; i++) printf "40 "; print 45}')
sed -i -e "s|^pair_style gran model hooke/stiffness tangential history|fix c1 all property/global surfaceLiquidContentInitial scalar 6.9\n\
fix c2 all property/global surfaceTension scalar 0.07275\nfix c3 all property/global fluidViscosity scalar 0.001\n\
fix c4 all property/global contactAngle peratomtype $angles\nfix c5 all property/global minSeparationDistanceRatio scalar 1.01\n\
fix c6 all property/global maxSeparationDistanceRatio scalar 1.1\n&|" \
    -e "s|model hooke/stiffness tangential history|& cohesion easo/capillary/viscous|" "$work/case_easo/in.screen"

models="dry easo wetdem"
declare -A whole settled
for ((r = 0; r < repeats; r++)); do
    for model in $models; do
        dir="$work/case_$model"
        rm -rf "$dir/post" "$dir/dump"
        (cd "$dir" && run_liggghts "$wetdem" in.screen "$np" out.txt) || { echo "$model run failed:"; tail -20 "$dir/out.txt"; exit 1; }
        dt=$(awk '$1 == "timestep" {print $2}' "$dir/in.screen")
        read -r all bed_part < <(awk -v dt="$dt" -v bed="$bed" '
            /^Loop time of/ { step += $9; all += $4; if (step * dt > bed) part += $4 }
            END { print all, part }' "$dir/out.txt")
        whole[$model]="$(smaller "${whole[$model]:-}" "$all")"
        settled[$model]="$(smaller "${settled[$model]:-}" "$bed_part")"
    done
done
printf 'screening scene%s, %s s, np %s, best of %s\n' "${CASE:+ (Table 4 case $CASE)}" "$seconds" "$np" "$repeats"
printf '%-8s %12s %8s %14s %8s\n' model "whole [s]" "x dry" "bed [s]" "x dry"
for model in $models; do
    awk -v m="$model" -v a="${whole[$model]}" -v b="${settled[$model]}" -v da="${whole[dry]}" -v db="${settled[dry]}" \
        'BEGIN {printf "%-8s %12.2f %8.2f %14.2f %8.2f\n", m, a, a / da, b, b / db}'
done
