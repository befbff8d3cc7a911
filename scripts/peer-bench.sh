#!/usr/bin/env sh
# Times Mesa llvmpipe and texrast on the same machine, in one sitting, and prints the
# ratio texrast / llvmpipe per (scene, filter) at 1920x1080 on 2 threads.
#
# Needs the peer harness (not part of this repository): set PEERS to the folder that
# holds llvmpipe_bench.py (default ../shared/peers) and install it once with
# `sh $PEERS/setup.sh` (Mesa 25.0.7 from Debian bookworm-backports, run as root).
set -eu
cd "$(dirname "$0")/.."
PEERS=${PEERS:-../shared/peers}
OUT=${OUT:-/tmp/texrast-peer-bench}
# The texrast filters to time (llvmpipe always runs its whole set).
FILTERS=${FILTERS:-nearest,bilinear,trilinear,aniso,feline,ewa}
mkdir -p "$OUT"
cargo build --release --quiet
python3 "$PEERS/llvmpipe_bench.py" --out "$OUT" --threads 2 --repeat 1 >"$OUT/llvmpipe.log"
./target/release/texrast bench --threads 2 --frames 30 --warmup 5 \
    --filters "$FILTERS" --max-aniso 16 \
    --json "$OUT/texrast.json" >"$OUT/texrast.md"
python3 - "$OUT" <<'PY'
import json, statistics, sys
out = sys.argv[1]
peer = json.load(open(f"{out}/llvmpipe_results.json"))
ours = json.load(open(f"{out}/texrast.json"))
def peer_ms(scene, filt):
    # runs[threads] is a list of repeats, each with per-(scene, filter) medians.
    meds = [r["median_ms"] for rep in peer["runs"].get("2", [])
            for r in rep["results"] if r["scene"] == scene and r["filter"] == filt]
    return statistics.median(meds) if meds else None
print("| scene | filter | llvmpipe ms | texrast ms | texrast / llvmpipe |")
print("|---|---|---|---|---|")
# texrast's anisotropic filters (max anisotropy 16) are compared with llvmpipe's aniso16.
PEER_FILTER = {"aniso": "aniso16", "feline": "aniso16", "ewa": "aniso16"}
for r in ours:
    p = peer_ms("mesh" if r["scene"] == "sphere" else r["scene"], PEER_FILTER.get(r["filter"], r["filter"]))
    ratio = f"{r['median_ms'] / p:.2f}" if p else "-"
    print(f"| {r['scene']} | {r['filter']} | {f'{p:.2f}' if p else '-'} | {r['median_ms']:.2f} | {ratio} |")
PY
