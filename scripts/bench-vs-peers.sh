#!/usr/bin/env bash
# The station side by side with what users would pick instead, on the same jobs, timed the
# same way (median of repeated runs; data generation not timed):
#   best-fit of 1,000,000 pairs  vs numpy's SVD solution and scipy's Rotation.align_vectors
#   FK of the IRB 2400 + tool    vs Pinocchio (PyPI `pin`), results compared too
#   Modbus TCP polling           vs a pymodbus client, both against the same server process
#                                (examples/bench_peers.rs serve: the plc-modbus-f32 registers)
# The peers go into a temporary virtual environment (pip: numpy scipy pin pymodbus), removed
# at the end; VENV=DIR keeps one there and reuses it. Loopback only; stops by itself.
#   scripts/bench-vs-peers.sh            prints the JSON lines, then the table of ratios
set -euo pipefail
cd "$(dirname "$0")/.."

if [ -n "${VENV:-}" ]; then
    venv=$VENV
else
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' EXIT
    venv=$tmp/venv
fi
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check numpy scipy pin pymodbus
fi
py=("$venv/bin/python" scripts/bench_peers.py)
# Our best-fit and FK run on one thread: so do the peers' BLAS calls.
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1

cargo build --release --quiet --example bench_peers
ours=target/release/examples/bench_peers
results=$(mktemp)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)" >&2

"$ours" best-fit | tee -a "$results"
"${py[@]}" best-fit | tee -a "$results"

fk=$("$ours" fk)
echo "$fk" | tee -a "$results"
"${py[@]}" fk "$fk" | tee -a "$results"

polls=${POLLS:-5000}
coproc SERVER { "$ours" serve 600; }
read -r line <&"${SERVER[0]}"
address=$(echo "$line" | sed 's/.*"address":"\([^"]*\)".*/\1/')
"$ours" poll "$address" "$polls" | tee -a "$results"
"${py[@]}" poll "$address" "$polls" | tee -a "$results"
eval "exec ${SERVER[1]}>&-"
wait "$SERVER_PID" || true

echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
echo
"${py[@]}" table "$results"
rm -f "$results"
