#!/usr/bin/env bash
# Runs fuzz targets one after the other (never two at once), at the lowest CPU priority.
#   fuzz/run.sh [SECONDS] [TARGET...]     default: 600 s each, every target
# Corpora grow in fuzz/corpus/<target> (not committed); crashes land in fuzz/artifacts/<target>.
# Read-only seeds: fuzz/seeds/<target> and the repository's own example files.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-600}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(RUSTC_BOOTSTRAP=1 cargo fuzz list)
fi
seeds() {
    case "$1" in
        points_file) echo ../config/examples ;;
        cell_file) echo ../config/cells ;;
        recording) echo ../mocks ;;
        result_file) echo ../tests/data/results ;;
        apply_*) echo ../tests/data/programs ;;
    esac
    [ -d "seeds/$1" ] && echo "seeds/$1"
    [ -d "regressions/$1" ] && echo "regressions/$1"
    return 0
}
for target in "${targets[@]}"; do
    mkdir -p "corpus/$target"
    echo "== $target: $seconds s ($(date -u +%H:%M:%S))"
    # shellcheck disable=SC2046
    RUSTC_BOOTSTRAP=1 nice -n 19 cargo fuzz run -O -s none "$target" "corpus/$target" \
        $(for d in $(seeds "$target"); do [ -d "$d" ] && echo "$d"; done) \
        -- -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        || echo "!! $target stopped on a crash: see fuzz/artifacts/$target"
done
