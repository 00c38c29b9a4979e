#!/usr/bin/env bash
# Copy to .whl/ with the wheelhouse (shared/scripts/gpu-wheelhouse.sh) and start with
#   bash .whl/gpu_lease.sh start .whl/gpu_protocol_jaco.sh 540   (then: bash /tmp/whl/gpu_lease.sh wait 540, back to back)
# GPU job: train the Jaco protocol's runs (ROBOT=pr2, baxter or sawyer: that robot's), METHODS' and the
# td3-td3 partners', side by side, one process each on one GPU, then the protocol (evaluation, tables), eval.py
# on the partners, then the evaluation benchmark.
# RUNS, EVAL=0, BENCH=0 and EXTRA shorten it (below); IMPL=warp trains and evaluates on MuJoCo Warp (then carry
# .wp/w1 .. .wp/w4 in the next four calls, as gpu_impl_bench.sh's header says); runs that an earlier lease finished come back in as
# .whl/runs/pol-<run>.tgz. Results under /tmp/res. The code runs from a snapshot
# (/tmp/code) taken at the start, so later calls that copy a changed checkout do not touch it; at the end,
# scripts/gpu_after.sh of the then-current checkout runs if it exists (a second job for the same lease).
set -u
LIVE=$PWD
rm -rf /tmp/code && mkdir -p /tmp/code && tar -C "$LIVE" --exclude=./.whl --exclude=./.wp --exclude=./.git -cf - . | tar -C /tmp/code -xf -
cd /tmp/code
export PYTHONPATH=/tmp/site:/tmp/code PYTHONUNBUFFERED=1 MUJOCO_GL=egl
R=/tmp/res; mkdir -p $R
log() { echo "$(date +%T) $*" >> $R/queue.log; }
IMPL=${IMPL:-jax}
if [ "$IMPL" = warp ]; then  # warp-lang in two parts (shared/scripts/warp-parts.sh), carried by the next calls
  . /tmp/whl/gpu_warp.sh; export PYTHONPATH=/tmp/site-warp:$PYTHONPATH
fi
# runs finished in earlier leases, as gpu_lease.sh returned them (pol-<run>.tgz: config, metrics, last policies),
# carried in .whl/runs/: the protocol finds them done and trains only the rest
# carried in .whl/runs/ or committed in docs/bench/protocol/$ROBOT/policies/ (under 5 MB; it travels with the checkout)
# ROBOT: the robot whose protocol runs (default jaco; its partners are its own, trained by the same plan)
ROBOT=${ROBOT:-jaco}
: > /tmp/restored.txt
# RESTORE: which committed policies to restore (a glob; default all: the fast preset's seven Jaco runs). A job
# that trains the TD3 rows anew in another layout (next16: RESTORE="pol-jaco-ppo-*") restores only the PPO ones,
# since the committed TD3 runs would hold the new runs' directories
for t in /tmp/whl/runs/pol-*.tgz "$LIVE"/docs/bench/protocol/$ROBOT/policies/${RESTORE:-pol-*}.tgz; do
  [ -f "$t" ] && tar -xzf "$t" -C /tmp && log "restored $(basename $t)" && basename "$t" .tgz >> /tmp/restored.txt
done
# METHODS: the table's methods (default ppo-lppo-adv, the paper's headline row; all six over several leases).
# RUNS: which of the plan's runs (as plan.txt lists them: the methods, then the partners) to train side by side
# (default all; e.g. RUNS=1 with the default METHODS for the partners alone); runs found done stop at once
METHODS=${METHODS:-ppo-lppo-adv}
set -- $METHODS
RUNS=${RUNS:-$(seq -s ' ' 0 $#)}
set -- $RUNS
# TRAIN_MEM: each training process's GPU share (default: 0.8 over the runs, at most 0.4)
export XLA_PYTHON_CLIENT_MEM_FRACTION=${TRAIN_MEM:-$(python3 -c "print(round(min(0.4, 0.8 / $#), 2))")}
# EXTRA: protocol flags after these (a CPU smoke run: EXTRA="--steps 400 --partner-steps 400 --num-envs 2 ...")
ARGS="--robots $ROBOT --methods $METHODS --seeds 3 --partners 5 --impl $IMPL --run-root /tmp/runs --out $R/protocol ${EXTRA:-}"
nvidia-smi > $R/nvidia-smi.txt 2>&1
# TRAIN_EXTRA: flags of the training's plan only (TRAIN_EXTRA="--actor average": the TD3 caregivers' runs keep
# their actors' averages, which the online evaluation's plan finds as its runs: both tables from one training)
python -m mjx_assist.protocol $ARGS ${TRAIN_EXTRA:-} --dry-run > $R/plan.txt 2>&1; log "dry run rc=$?"
T0=$SECONDS
pids=()
for k in $RUNS; do
  (python -m mjx_assist.protocol $ARGS ${TRAIN_EXTRA:-} --only-run $k > $R/train_$k.log 2>&1; log "run $k rc=$? after $((SECONDS - T0)) s") &
  pids+=($!)
done
( while [ ! -f $R/TRAINED ]; do sleep 60; for k in $RUNS; do log "run $k: $(tail -c 300 $R/train_$k.log | tr '\r' '\n' | tail -n 1)"; done; done ) &
wait "${pids[@]}"
touch $R/TRAINED; log "training done after $((SECONDS - T0)) s"
mkdir -p $R/runs
for d in /tmp/runs/*/; do n=$(basename $d); mkdir -p $R/runs/$n; cp $d/config.json $d/metrics.csv $R/runs/$n/ 2>/dev/null; done
# MID: a command run from the checkout between training and evaluation, on a GPU the training has freed (a short
# second job that should not wait for the evaluation, e.g. gpu_combo.sh's env benchmark)
if [ -n "${MID:-}" ]; then (cd "$LIVE" && env -u XLA_PYTHON_CLIENT_MEM_FRACTION bash -c "$MID"); log "mid rc=$?"; fi
T1=$SECONDS
# EVAL=0: train only, no evaluation nor its benchmark (the full command would train any run still missing)
if [ "${EVAL:-1}" = 1 ]; then
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.75 python -m mjx_assist.protocol $ARGS > $R/protocol.log 2>&1; log "protocol rc=$? in $((SECONDS - T1)) s"
  # issue 23's TD3-TD3 row in the fast preset: the partners' own pairs, 10 deterministic episodes per seed
  # (EVALPY=0: not here; on the CPU from the returned policies, which leaves the GPU's minutes to training)
  for d in /tmp/runs/$ROBOT-td3-td3-*/; do
    [ "${EVALPY:-1}" = 1 ] || break
    grep -qx "pol-$(basename $d)" /tmp/restored.txt && continue  # evaluated by the lease that trained it
    XLA_PYTHON_CLIENT_MEM_FRACTION=0.75 python eval.py --checkpoint $d --episodes 10 --json $R/runs/$(basename $d)/eval.json \
      > $R/eval_partners.log 2>&1; log "eval $(basename $d) rc=$?"
  done
  T2=$SECONDS  # BENCH=0: no evaluation benchmark (fused against per-pairing), for a short lease; BENCH_ARGS:
  # its flags (--no-all: only the subset fused and one pairing at a time, when fused_all is measured already)
  if [ "${BENCH:-1}" = 1 ]; then
    XLA_PYTHON_CLIENT_MEM_FRACTION=0.75 python -m mjx_assist.studies.bench_eval --robot $ROBOT --seeds 3 --partners 5 \
      --subset 10 ${BENCH_ARGS:-} --out $R/bench_eval.jsonl > $R/bench_eval.log 2>&1; log "bench_eval rc=$? in $((SECONDS - T2)) s"
  fi
fi
if [ -f "$LIVE/scripts/gpu_after.sh" ]; then
  rm -rf /tmp/code2 && mkdir -p /tmp/code2 && tar -C "$LIVE" --exclude=./.whl --exclude=./.wp --exclude=./.git -cf - . | tar -C /tmp/code2 -xf -
  (cd /tmp/code2 && PYTHONPATH=/tmp/site:/tmp/code2 bash scripts/gpu_after.sh); log "after rc=$?"
fi
[ -n "${NO_DONE:-}" ] || touch $R/DONE  # a combined job (gpu_combo.sh) goes on
