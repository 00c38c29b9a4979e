#!/usr/bin/env bash
# Before a lease: copies the GPU job files and a snapshot of HEAD's code (.whl/warpcode) into .whl/, optionally
# replaces .whl/runs/ with the given policies of earlier runs (pol-<run>.tgz, as gpu_lease.sh returns them), and
# checks that call 1 (carry .whl) fits a device call's 64 MiB and that warp-lang's two parts are at hand.
#   bash scripts/gpu_prepare.sh [POL_TGZ ...]
set -euo pipefail
cd "$(dirname "$0")/.."
die() { echo "gpu_prepare.sh: $*" >&2; exit 1; }
[ -d .whl ] || die "no .whl: build it with ../shared/scripts/gpu-wheelhouse.sh .whl"
for t in "$@"; do [ -f "$t" ] || die "no such file: $t"; done
cp scripts/gpu_*.sh .whl/
rm -rf .whl/warpcode && mkdir -p .whl/warpcode
git archive HEAD mjx_assist assets pyproject.toml train.py eval.py | tar -x -C .whl/warpcode
if [ $# -gt 0 ]; then rm -rf .whl/runs && mkdir -p .whl/runs && cp "$@" .whl/runs/; fi
size=$(du -sb .whl | cut -f1)
echo "runs carried: $(ls .whl/runs 2>/dev/null | tr '\n' ' ')"
echo "call 1 carries .whl: $((size / 1048576)) MiB"
[ "$size" -lt $((64 * 1048576)) ] || die ".whl is over 64 MiB: carry fewer runs"
for p in p1 p2; do [ -f ".wp/$p/part" ] || echo "warning: no .wp/$p/part (../shared/scripts/warp-parts.sh .wp)" >&2; done
