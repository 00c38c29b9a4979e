#!/usr/bin/env bash
# Before a lease: copies the GPU job files and a snapshot of HEAD's code (.whl/warpcode) into .whl/, optionally
# replaces .whl/runs/ with the given policies of earlier runs (pol-<run>.tgz, as gpu_lease.sh returns them), and
# checks that call 1 (carry .whl) fits a device call's 64 MiB, the checkout's own files included, and that
# warp-lang's two parts are at hand. Runs that do not fit beside the wheels go to .runs/ instead: a later call
# carries it (carry [".runs"]), and gpu_lease.sh adds them to the job's runs (before its protocol stage reads them).
# When the checkout (its committed policies) grows so that even the wheels alone do not fit beside it, the largest
# wheels go to .whl0/, which a staging call carries first (carry [".whl0"], `mkdir -p /tmp/whl0 && cp .whl0/* /tmp/whl0/`);
# where .whl0 does not fit beside the checkout either, its wheels are spread over .whl0, .whl0b, .whl0c, ...,
# one staging call each (`mkdir -p /tmp/whl0 && cp .whl0b/* /tmp/whl0/`, as for .whl0); gpu_lease.sh start adds
# them all.
# BASE_COMMIT=<commit> also snapshots that commit's code into .whl/basecode, for a job that times it beside HEAD's.
#   [BASE_COMMIT=<commit>] bash scripts/gpu_prepare.sh [POL_TGZ ...]
set -euo pipefail
cd "$(dirname "$0")/.."
die() { echo "gpu_prepare.sh: $*" >&2; exit 1; }
[ -d .whl ] || die "no .whl: build it with ../shared/scripts/gpu-wheelhouse.sh .whl"
# the snapshot is HEAD's, so code edited but not committed would stay behind unseen (2026-12-24: a flag added
# after the snapshot ended its arm on the GPU, after its compile)
git diff --quiet HEAD -- mjx_assist assets pyproject.toml train.py eval.py \
  || die "the code has uncommitted changes: commit them first (the GPU gets HEAD's snapshot)"
for t in "$@"; do [ -f "$t" ] || die "no such file: $t"; done
for d in /.runs/ /.whl0/ "/.whl0?/"; do grep -qxF "$d" .git/info/exclude 2>/dev/null || echo "$d" >> .git/info/exclude; done
# wheels staged in .whl0* by an earlier preparation come back first, then are set aside again if need be
for d in .whl0 .whl0?; do if [ -d "$d" ]; then mv "$d"/*.whl .whl/ 2>/dev/null || true; rm -rf "$d"; fi; done
cp scripts/gpu_*.sh .whl/
rm -rf .whl/warpcode && mkdir -p .whl/warpcode
git archive HEAD mjx_assist assets pyproject.toml train.py eval.py | tar -x -C .whl/warpcode
rm -rf .whl/basecode
if [ -n "${BASE_COMMIT:-}" ]; then
  mkdir -p .whl/basecode
  git archive "$BASE_COMMIT" mjx_assist assets pyproject.toml | tar -x -C .whl/basecode
fi
limit=$((64 * 1048576))
# what travels with every call besides the carried paths: tracked and untracked-not-ignored files
# (one du over the whole list: xargs could split it and leave only its last part's total; a tracked file missing
# from the checkout does not travel and is skipped)
tree=$(git ls-files -z --cached --others --exclude-standard | { du -cb --files0-from=- 2>/dev/null || true; } | tail -1 | cut -f1)
# the largest wheels to .whl0 (a staging call) until call 1 fits with 4 MiB spare for runs
while [ $(( $(du -sb .whl | cut -f1) + tree )) -ge $((limit - 4 * 1048576)) ]; do
  w=$(ls -S .whl/*.whl 2>/dev/null | head -1); [ -n "$w" ] || die "the checkout alone leaves no room for the wheels"
  mkdir -p .whl0 && mv "$w" .whl0/
done
if [ $# -gt 0 ]; then
  rm -rf .whl/runs .runs && mkdir -p .whl/runs
  # smallest first into .whl/runs while call 1 fits (2 MiB kept spare), the rest into .runs/
  for t in $(ls -S -r "$@"); do
    if [ $(( $(du -sb .whl | cut -f1) + $(stat -c %s "$t") + tree )) -lt $((limit - 2 * 1048576)) ]; then
      cp "$t" .whl/runs/
    else
      mkdir -p .runs && cp "$t" .runs/
    fi
  done
fi
size=$(du -sb .whl | cut -f1)
echo "runs carried by call 1 (.whl/runs): $(ls .whl/runs 2>/dev/null | tr '\n' ' ')"
echo "call 1 carries .whl: $((size / 1048576)) MiB, with the checkout $(( (size + tree) / 1048576 )) MiB"
[ $((size + tree)) -lt "$limit" ] || die ".whl and the checkout are over 64 MiB: carry fewer runs"
if [ -d .whl0 ]; then
  # spread over staging dirs, largest wheel first, each under the limit beside the checkout
  names=(.whl0 .whl0b .whl0c .whl0d)
  mkdir -p .whl0.all && mv .whl0/*.whl .whl0.all/ && rm -rf .whl0
  for w in $(ls -S .whl0.all/*.whl); do
    placed=
    for d in "${names[@]}"; do
      used=0; [ -d "$d" ] && used=$(du -sb "$d" | cut -f1)
      if [ $((used + $(stat -c %s "$w") + tree)) -lt "$limit" ]; then mkdir -p "$d" && mv "$w" "$d/" && placed=1 && break; fi
    done
    [ -n "$placed" ] || die "$(basename "$w") and the checkout are over 64 MiB"
  done
  rmdir .whl0.all
  for d in "${names[@]}"; do
    [ -d "$d" ] || continue
    s0=$(du -sb "$d" | cut -f1)
    echo "a staging call before call 1 carries $d: $(ls "$d" | tr '\n' ' ')($(( (s0 + tree) / 1048576 )) MiB with the checkout); command: mkdir -p /tmp/whl0 && cp $d/* /tmp/whl0/"
  done
fi
if [ -d .runs ]; then
  r=$(du -sb .runs | cut -f1)
  echo "runs for a later call (carry [\".runs\"]): $(ls .runs | tr '\n' ' ')($(( (r + tree) / 1048576 )) MiB with the checkout)"
  [ $((r + tree)) -lt "$limit" ] || die ".runs and the checkout are over 64 MiB"
fi
# warp-lang's two parts (58 MB each) no longer fit a call beside the checkout: four of 30 MB, one per call
# (three of 40 MB left 3 MiB beside the 23 MiB checkout of 2026-12-22, which then grew by the protocol's outputs)
if [ -f .wp/p1/part ] && [ -f .wp/p2/part ] && [ ! -f .wp/w4/part ]; then
  rm -rf .wp/w1 .wp/w2 .wp/w3 .wp/w4 .wp/split && mkdir -p .wp/split
  cat .wp/p1/part .wp/p2/part | split -b 30000000 -d - .wp/split/part
  for i in 1 2 3 4; do mkdir -p .wp/w$i && mv .wp/split/part0$((i - 1)) .wp/w$i/part; done
  rmdir .wp/split
fi
for p in w1 w2 w3 w4; do
  if [ -f ".wp/$p/part" ]; then
    [ $(( $(stat -c %s ".wp/$p/part") + tree )) -lt "$limit" ] || die ".wp/$p and the checkout are over 64 MiB"
  else
    echo "warning: no .wp/$p/part (../shared/scripts/warp-parts.sh .wp, then this script)" >&2
  fi
done
