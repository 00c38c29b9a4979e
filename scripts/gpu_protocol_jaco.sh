#!/usr/bin/env bash
# Copy to .whl/ with the wheelhouse (shared/scripts/gpu-wheelhouse.sh) and start with
#   bash .whl/gpu_lease.sh start .whl/gpu_protocol_jaco.sh 540   (then: bash .whl/gpu_lease.sh wait 540, back to back)
# Prepared 2026-12-17; not yet run (no GPU started that session).
# GPU job: train the Jaco protocol's runs side by side (3 processes on one GPU), then the protocol
# (evaluation, tables), then the evaluation benchmark. Results under /tmp/res.
set -u
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.25 MUJOCO_GL=egl
R=/tmp/res; mkdir -p $R
log() { echo "$(date +%T) $*" >> $R/queue.log; }
ARGS="--robots jaco --methods ppo-ppo ppo-lppo-adv --seeds 3 --partners 5 --run-root /tmp/runs --out $R/protocol"
nvidia-smi > $R/nvidia-smi.txt 2>&1
python -m mjx_assist.protocol $ARGS --dry-run > $R/plan.txt 2>&1; log "dry run rc=$?"
T0=$SECONDS
pids=()
for k in 0 1 2; do
  (python -m mjx_assist.protocol $ARGS --only-run $k > $R/train_$k.log 2>&1; log "run $k rc=$? after $((SECONDS - T0)) s") &
  pids+=($!)
done
( while [ ! -f $R/TRAINED ]; do sleep 60; for k in 0 1 2; do log "run $k: $(tail -c 300 $R/train_$k.log | tail -n 1)"; done; done ) &
wait "${pids[@]}"
touch $R/TRAINED; log "training done after $((SECONDS - T0)) s"
T1=$SECONDS
python -m mjx_assist.protocol $ARGS > $R/protocol.log 2>&1; log "protocol rc=$? in $((SECONDS - T1)) s"
mkdir -p $R/runs
for d in /tmp/runs/*/; do n=$(basename $d); mkdir -p $R/runs/$n; cp $d/config.json $d/metrics.csv $R/runs/$n/ 2>/dev/null; done
# the newest checkpoint of each run without its training state: what evaluation reads (a later session reuses it)
list=$(for d in /tmp/runs/*/; do n=$(basename $d); c=$(ls $d/checkpoints | grep -E '^[0-9]+$' | sort -n | tail -1); echo "runs/$n/config.json runs/$n/checkpoints/$c"; done)
tar --exclude='*/carry' -czf /tmp/policies.tgz -C /tmp $list 2>>$R/queue.log; ls -la /tmp/policies.tgz >> $R/queue.log
python -m mjx_assist.studies.bench_eval --robot jaco --methods ppo-ppo ppo-lppo-adv --subset 10 --no-all --out $R/bench_eval.jsonl > $R/bench_eval.log 2>&1; log "bench rc=$?"
touch $R/DONE
