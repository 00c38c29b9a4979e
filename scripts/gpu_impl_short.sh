#!/usr/bin/env bash
# Short Warp-vs-JAX job (issue 22) for a lease of about 8 minutes: the env benchmark of both backends side by side
# at 8192 envs, warp at 32768, the evaluation benchmark (issue 20), then ppo-lppo-adv training throughput on both.
# Copy to .whl/ with the wheelhouse and the code in .whl/warpcode; calls back to back: carry .whl with
#   bash .whl/gpu_lease.sh start .whl/gpu_impl_short.sh 3, then carry .wp/p1 with "wait 1", then .wp/p2 with "wait 540".
set -u
LIVE=$PWD
R=/tmp/res; mkdir -p $R
log() { echo "$(date +%T) $*" >> $R/queue.log; }
rm -rf /tmp/wcode && mkdir -p /tmp/wcode && tar -C "$LIVE/.whl/warpcode" -cf - . | tar -C /tmp/wcode -xf -
nvidia-smi > $R/nvidia-smi.txt 2>&1
export PYTHONUNBUFFERED=1 MUJOCO_GL=egl
for i in $(seq 90); do [ -f "$LIVE/.wp/p1/part" ] && [ -f "$LIVE/.wp/p2/part" ] && break; sleep 2; done
cat "$LIVE/.wp/p1/part" "$LIVE/.wp/p2/part" > /tmp/warp.zip && mkdir -p /tmp/site-warp && (cd /tmp/site-warp && unzip -q -o /tmp/warp.zip)
log "warp-lang unpacked rc=$?"
cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode
python -c "import warp; print(warp.__version__)" > $R/warp_version.txt 2>&1; log "warp import rc=$?"
python -m mjx_assist.studies.bench --robot jaco --batch 8192 --steps 50 --repeats 2 --impl jax warp \
  --out $R/bench_impl.jsonl > $R/bench_8192.log 2>&1; log "bench jax+warp 8192 rc=$?"
python -m mjx_assist.studies.bench --robot jaco --batch 32768 --steps 50 --repeats 2 --impl warp \
  --out $R/bench_impl.jsonl > $R/bench_32768.log 2>&1; log "bench warp 32768 rc=$?"
XLA_PYTHON_CLIENT_MEM_FRACTION=0.75 python -m mjx_assist.studies.bench_eval --robot jaco --subset 10 \
  --out $R/bench_eval.jsonl > $R/bench_eval.log 2>&1; log "bench_eval rc=$?"
python -m mjx_assist.studies.bench_train --robot jaco --method ppo-lppo-adv --impl warp jax \
  --epochs 2 --repeats 2 --out $R/bench_train_impl.jsonl > $R/bench_train.log 2>&1; log "bench_train rc=$?"
touch $R/DONE
