#!/usr/bin/env bash
# Train configurations side by side on one GPU (one process each, sharing its memory), then evaluate each
# as the paper does (10 episodes per seed, mean actions); metrics.csv, config.json and eval.json
# go to $OUT/<name>/ (three files a run: the device returns at most eight).
#   usage: scripts/gpu_ab.sh NAME "TRAIN.PY FLAGS" [NAME "FLAGS" ...]
set -u
n=$(( $# / 2 ))
# AB_MEM: the GPU memory share of all the runs together (default 0.9; less where another job shares the GPU)
export XLA_PYTHON_CLIENT_MEM_FRACTION=$(python3 -c "print(round(${AB_MEM:-0.9} / $n, 2))") PYTHONUNBUFFERED=1
pids=()
while [ $# -ge 2 ]; do
  name=$1 flags=$2; shift 2
  mkdir -p "$OUT/$name"
  mkdir -p "/tmp/logs/$name"
  # a latent receiver's run is evaluated with its corner styles' diversity too (eval.py --diversity)
  div=; case " $flags " in *-lppo*|*-ltd3*) div=--diversity ;; esac
  ( python train.py $flags --run-dir "/tmp/runs/$name" > "/tmp/logs/$name/train.log" 2>&1
    cp "/tmp/runs/$name/metrics.csv" "/tmp/runs/$name/config.json" "$OUT/$name/"
    python eval.py --checkpoint "/tmp/runs/$name" --episodes 10 $div --json "$OUT/$name/eval.json" \
      > "/tmp/logs/$name/eval.log" 2>&1
  ) &
  pids+=($!)
done
wait "${pids[@]}"
for d in /tmp/logs/*/; do echo "== $d"; grep -v "^\[" "$d/train.log" | tail -3; tail -2 "$d/train.log"; head -5 "$d/eval.log"; done
