# What the benchmark scripts of this folder share; sourced by them, not run. Strict mode, a
# scratch directory removed on exit ($work), Open MPI allowed to run as root (CI runs as root),
# and helpers for their figures.
set -euo pipefail
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# The wetdem binary at $1 (the release build beside this folder by default), as an absolute
# path; stops the script when there is none.
wetdem_binary() {
    local binary
    binary="$(realpath "${1:-$(dirname "${BASH_SOURCE[0]}")/../target/release/wetdem}")"
    [ -x "$binary" ] || { echo "no wetdem binary at $binary (cargo build --release)" >&2; exit 1; }
    echo "$binary"
}

# The smaller of a best so far ($1, empty before the first) and a new figure ($2).
smaller() { awk -v a="$1" -v b="$2" 'BEGIN {print (a == "" || b < a) ? b : a}'; }

# The median of the figures given as arguments.
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }

# Runs a command silently, its output shown only when it fails (a scene the case cannot take,
# for one: its error names the field).
quietly() {
    local log
    log="$("$@" 2>&1)" || { echo "$log" >&2; return 1; }
}

# Runs LIGGGHTS input $2 in the current directory with wetdem binary $1 on $3 MPI ranks (its
# own launcher), the output into file $4.
run_liggghts() { "$1" liggghts "$2" --np "$3" > "$4" 2>&1; }

# The loop time of the last `run` in a LIGGGHTS log [s].
last_loop_time() { awk '/^Loop time of/ {t = $4} END {print t}' "$1"; }
