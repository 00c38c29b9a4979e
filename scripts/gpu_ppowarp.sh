#!/usr/bin/env bash
# Issue 22's Warp arm: PPO-LPPO-adv on Jaco (3 seeds, 6 M, the protocol's config but --impl warp), trained
# and then evaluated by eval.py (10 deterministic episodes per seed) into /tmp/res/ab/ppowarp/. Run by
# gpu_combo.sh's jobs from the code snapshot /tmp/whl/warpcode, warp-lang from the parts calls 2 to 5 carry.
R=/tmp/res; A=$R/ab/ppowarp; mkdir -p $A
mkdir $A/started 2>/dev/null || exit 0  # once per lease (a wait call may start it early, by hand)
log() { echo "$(date +%T) $*" >> $R/queue.log; }
. /tmp/whl/gpu_warp.sh
[ -d /tmp/wcode ] || cp -r /tmp/whl/warpcode /tmp/wcode
cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1 \
  XLA_PYTHON_CLIENT_MEM_FRACTION=${PPOWARP_MEM:-0.15}
log "ppowarp starts"
python train.py --robot jaco --num-seeds 3 --method ppo-lppo-adv --impl warp --run-dir /tmp/runs/ppowarp \
  > $A/train.log 2>&1; log "ppowarp rc=$?"
cp /tmp/runs/ppowarp/metrics.csv /tmp/runs/ppowarp/config.json $A/
python eval.py --checkpoint /tmp/runs/ppowarp --episodes 10 --json $A/eval.json > $A/eval.log 2>&1
log "eval ppowarp rc=$?"
