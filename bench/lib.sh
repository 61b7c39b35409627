# Shared by bench/dense_bed and bench/vs_liggghts (sourced, not run): locating
# the repository, building grist when it is missing, the cached settle stage,
# the timed Grist run and reading numbers out of summary.json.
# Callers run with set -euo pipefail; command substitutions keep -e too.
shopt -s inherit_errexit

BENCH_REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BENCH_DIR="$BENCH_REPO/bench"
BENCH_WORK="$BENCH_REPO/build/bench"
GRIST="$BENCH_REPO/build/grist"
SETTLE_SCENE="$BENCH_DIR/scenes/dense_bed_settle.yaml"
TIMED_SCENE="$BENCH_DIR/scenes/dense_bed_timed.yaml"
# dense_bed_timed.yaml reads the packing from here (relative to its folder).
SETTLE_OUT="$BENCH_WORK/dense_bed/settle"
TIMED_STEPS=10000
# Command prefix for the timed grist runs (e.g. taskset -c 0); empty = none.
BENCH_LAUNCH=()
BEAD_DENSITY=2500

bench_log() { echo "[bench] $*" >&2; }
bench_die() { echo "[bench] error: $*" >&2; exit 1; }

# Value of a top-level key of a flat JSON object (numbers and strings; strings
# lose their quotes). Empty output when the key is absent.
json_value() {
    local file=$1 key=$2
    awk -v key="$key" '
        BEGIN { RS = "[,{}]" }
        {
            pos = index($0, "\"" key "\"")
            if (pos == 0) next
            rest = substr($0, pos + length(key) + 2)
            sub(/^[[:space:]]*:[[:space:]]*/, "", rest)
            sub(/[[:space:]]+$/, "", rest)
            gsub(/^"|"$/, "", rest)
            print rest
            exit
        }' "$file"
}

# Builds build/grist (Release) when it does not exist yet.
ensure_grist() {
    if [[ -x "$GRIST" ]]; then
        return
    fi
    bench_log "build/grist is missing; building it (Release)"
    "$BENCH_REPO/scripts/setup" >&2
    cmake -S "$BENCH_REPO" -B "$BENCH_REPO/build" -DCMAKE_BUILD_TYPE=Release >&2
    cmake --build "$BENCH_REPO/build" -j2 --target grist >&2
    [[ -x "$GRIST" ]] || bench_die "the build did not produce $GRIST"
}

# Fails unless DIR/summary.json says the run completed.
require_completed() {
    local dir=$1 status
    [[ -f "$dir/summary.json" ]] || bench_die "no summary.json in $dir"
    status=$(json_value "$dir/summary.json" status)
    [[ "$status" == completed ]] || bench_die "run in $dir ended with status '$status'"
}

# Settles the bed once. The result is reused while dense_bed_settle.yaml is
# unchanged (its sha256 is kept beside the output); pass "force" to redo it.
settle_packing() {
    local mode=${1:-} hash
    hash=$(sha256sum "$SETTLE_SCENE" | cut -d' ' -f1)
    if [[ "$mode" != force && -f "$SETTLE_OUT/scene.sha256" && -f "$SETTLE_OUT/final_particles.csv" \
          && "$(cat "$SETTLE_OUT/scene.sha256")" == "$hash" \
          && "$(json_value "$SETTLE_OUT/summary.json" status 2>/dev/null)" == completed ]]; then
        bench_log "reusing the settled packing in ${SETTLE_OUT#"$BENCH_REPO"/} (scene unchanged)"
        return
    fi
    bench_log "settling the bed (${SETTLE_SCENE#"$BENCH_REPO"/}, 0.4 s simulated, 2 threads); done once, then cached"
    rm -rf "$SETTLE_OUT"
    mkdir -p "$SETTLE_OUT"
    "$GRIST" run "$SETTLE_SCENE" --out "$SETTLE_OUT" --threads 2 --quiet >&2 \
        || bench_die "the settle run failed (see above)"
    require_completed "$SETTLE_OUT"
    echo "$hash" > "$SETTLE_OUT/scene.sha256"
    bench_log "settled: $(awk -v density="$BEAD_DENSITY" -f "$BENCH_DIR/particle_stats.awk" "$SETTLE_OUT/final_particles.csv")"
}

# Runs the timed 10,000-step stage: timed_grist_run OUT_DIR THREADS [grist options...]
# Extra options (e.g. --set neighbor.skin=...) go to grist unchanged.
timed_grist_run() {
    local out=$1 threads=$2 steps
    shift 2
    rm -rf "$out"
    mkdir -p "$out"
    bench_log "grist, $threads thread(s), $TIMED_STEPS steps"
    "${BENCH_LAUNCH[@]}" "$GRIST" run "$TIMED_SCENE" --out "$out" --threads "$threads" --quiet "$@" >&2 \
        || bench_die "the timed grist run on $threads thread(s) failed (see above)"
    require_completed "$out"
    steps=$(json_value "$out/summary.json" steps)
    [[ "$steps" == "$TIMED_STEPS" ]] \
        || bench_die "grist ran $steps steps instead of $TIMED_STEPS (check time.duration / time.dt)"
    bench_log "  loop $(awk -v s="$(json_value "$out/summary.json" wall_seconds)" 'BEGIN { printf "%.3f", s }') s"
}

# Warns when other processes keep the CPUs busy (sampled over one second of
# /proc/stat), since timings are then not comparable with a quiet machine.
warn_if_busy() {
    local busy
    busy=$( { head -n 1 /proc/stat; sleep 1; head -n 1 /proc/stat; } | awk '
        { idle[NR] = $5 + $6; total[NR] = 0; for (i = 2; i <= NF; i++) total[NR] += $i }
        END { dt = total[2] - total[1]; if (dt > 0) printf "%d", 100 * (1 - (idle[2] - idle[1]) / dt); else print 0 }')
    if (( busy > 15 )); then
        bench_log "warning: the CPUs are ${busy} % busy with other work; timings will be noisy and low"
    fi
}

# Parses the options both benchmarks take into settle_mode and repeats.
parse_bench_options() {
    local usage="usage: $(basename "$0") [--resettle] [--repeat N]"
    settle_mode=
    repeats=1
    while [[ $# -gt 0 ]]; do
        case "$1" in
            --resettle) settle_mode=force; shift ;;
            --repeat)
                [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "$usage" >&2; exit 2; }
                repeats=$2; shift 2 ;;
            -h|--help) echo "$usage"; exit 0 ;;
            *) echo "$usage" >&2; exit 2 ;;
        esac
    done
}

# The smaller of two numbers (an empty first argument counts as +infinity).
min_of() { awk -v a="$1" -v b="$2" 'BEGIN { print (a == "" || b + 0 < a + 0) ? b : a }'; }

# Particle-steps per second from a step count, particle count and seconds.
rate() { awk -v s="$1" -v n="$2" -v t="$3" 'BEGIN { printf "%.3g", s * n / t }'; }
