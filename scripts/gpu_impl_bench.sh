#!/usr/bin/env bash
# GPU job for one lease: the env benchmark of both physics backends (Jaco), then training throughput of one PPO
# and one TD3 method on each (issue 22). SHORT=1, for a lease of about 8 minutes: jax and warp side by side at
# 8192 envs, warp at 32768, the evaluation benchmark (issue 20), then ppo-lppo-adv's training throughput only.
# Copy to .whl/ with the wheelhouse and a copy of the code to benchmark in .whl/warpcode (code only, the call's
# 64 MiB: git archive HEAD mjx_assist assets pyproject.toml train.py eval.py | tar -x -C .whl/warpcode), then:
#   call 1 (carry .whl):   [SHORT=1] bash .whl/gpu_lease.sh start .whl/gpu_impl_bench.sh 5
#   calls 2 to 4 (carry .wp/w1, .wp/w2, .wp/w3): bash /tmp/whl/gpu_lease.sh wait 1   (.wp: warp-parts.sh .wp, then
#   gpu_prepare.sh splits its two parts in four: with the checkout, one of 58 MB no longer fits a call)
#   call 5 (carry .wp/w4): bash /tmp/whl/gpu_lease.sh wait 540, and then calls without carry
set -u
LIVE=$PWD
R=/tmp/res; mkdir -p $R
log() { echo "$(date +%T) $*" >> $R/queue.log; }
snapshot() { rm -rf "$2" && mkdir -p "$2" && tar -C "$1" --exclude=./.whl --exclude=./.wp --exclude=./.git -cf - . | tar -C "$2" -xf -; }
snapshot /tmp/whl/warpcode /tmp/wcode
nvidia-smi > $R/nvidia-smi.txt 2>&1
export PYTHONUNBUFFERED=1 MUJOCO_GL=egl
. /tmp/whl/gpu_warp.sh
cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode
if [ -n "${SHORT:-}" ]; then
  specs=("jax warp:8192" "warp:32768"); methods=ppo-lppo-adv epochs=2
else
  specs=("jax warp:8192" "warp:32768" "warp:16384"); methods="ppo-lppo-adv td3-ltd3-adv" epochs=4
fi
# SPECS (";" between specs, e.g. SPECS="jax warp:8192;warp:32768") replaces the specs above; ENV_ONLY=1 stops
# after them (a lease of 3-4 minutes)
if [ -n "${SPECS:-}" ]; then IFS=';' read -r -a specs <<< "$SPECS"; fi
# ROBOTS: the robots each spec runs on, one after the other (default jaco)
for spec in "${specs[@]}"; do  # "IMPLS:BATCH", the impls of one spec side by side in one process
  python -m mjx_assist.studies.bench --robot ${ROBOTS:-jaco} --batch ${spec#*:} --steps 50 --repeats 2 --impl ${spec%:*} \
    --out $R/bench_impl.jsonl >> $R/bench.log 2>&1; log "bench ${spec} rc=$?"
done
if [ -n "${ENV_ONLY:-}" ]; then [ -n "${NO_DONE:-}" ] || touch $R/DONE; exit 0; fi
if [ -n "${SHORT:-}" ]; then
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.75 python -m mjx_assist.studies.bench_eval --robot jaco --subset 10 \
    --out $R/bench_eval.jsonl > $R/bench_eval.log 2>&1; log "bench_eval rc=$?"
fi
python -m mjx_assist.studies.bench_train --robot jaco --method $methods --impl warp jax \
  --epochs $epochs --repeats 2 --out $R/bench_train_impl.jsonl > $R/bench_train.log 2>&1; log "bench_train rc=$?"
[ -n "${NO_DONE:-}" ] || touch $R/DONE  # a combined job (gpu_combo.sh) goes on
