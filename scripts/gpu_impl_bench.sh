#!/usr/bin/env bash
# GPU job for one lease: the env benchmark of both physics backends (Jaco), then training throughput of one PPO
# and one TD3 method on each (issue 22).
# Copy to .whl/ with the wheelhouse and a copy of the code to benchmark in .whl/warpcode, then, back to back:
#   call 1 (carry .whl):   bash .whl/gpu_lease.sh start .whl/gpu_impl_bench.sh 5
#   call 2 (carry .wp/p1): bash .whl/gpu_lease.sh wait 1          (.wp: shared/scripts/warp-parts.sh .wp)
#   call 3 (carry .wp/p2): bash .whl/gpu_lease.sh wait 540, and then calls without carry
set -u
LIVE=$PWD
R=/tmp/res; mkdir -p $R
log() { echo "$(date +%T) $*" >> $R/queue.log; }
snapshot() { rm -rf "$2" && mkdir -p "$2" && tar -C "$1" --exclude=./.whl --exclude=./.wp --exclude=./.git -cf - . | tar -C "$2" -xf -; }
snapshot "$LIVE" /tmp/code
snapshot "$LIVE/.whl/warpcode" /tmp/wcode
nvidia-smi > $R/nvidia-smi.txt 2>&1
export PYTHONUNBUFFERED=1 MUJOCO_GL=egl
for i in $(seq 90); do [ -f "$LIVE/.wp/p1/part" ] && [ -f "$LIVE/.wp/p2/part" ] && break; sleep 4; done
cat "$LIVE/.wp/p1/part" "$LIVE/.wp/p2/part" > /tmp/warp.zip && mkdir -p /tmp/site-warp && (cd /tmp/site-warp && unzip -q -o /tmp/warp.zip)
log "warp-lang unpacked rc=$?"
( cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode
  for spec in "warp 8192" "jax 8192" "warp 32768" "warp 16384"; do set -- $spec
    python -m mjx_assist.studies.bench --robot jaco --batch $2 --steps 50 --repeats 2 --impl $1 \
      --out $R/bench_impl.jsonl >> $R/bench_$1.log 2>&1; log "bench $1 $2 rc=$?"
  done )
# training throughput on both backends (fast preset, Jaco): one PPO and one TD3 method
( cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode
  python -m mjx_assist.studies.bench_train --robot jaco --method ppo-lppo-adv td3-ltd3-adv --impl warp jax \
    --epochs 4 --repeats 2 --out $R/bench_train_impl.jsonl > $R/bench_train.log 2>&1; log "bench_train rc=$?" )
[ -n "${NO_DONE:-}" ] || touch $R/DONE  # a combined job (gpu_combo.sh) goes on
