#!/bin/bash
# CPU evaluations of the next16 runs (2026-12-25)
cd /work/main && . .venv/bin/activate

T=/work/main/.runs/t16; O=/work/main/.runs/t22; C=/work/cpu16
M="ppo-ppo ppo-lppo ppo-lppo-adv td3-td3 td3-ltd3 td3-ltd3-adv"
s=$(date +%s)
python -m mjx_assist.protocol --robots jaco --methods $M --seeds 3 --partners 5 --z-grid 0 --run-root $T/runs \
  --out $C/online > $C/online.log 2>&1; echo "online rc=$? $(( $(date +%s)-s )) s" >> $C/queue.log
mkdir -p $C/average/evals && cp $C/online/evals/* $C/average/evals/
s=$(date +%s)
python -m mjx_assist.protocol --robots jaco --methods $M --seeds 3 --partners 5 --z-grid 0 --run-root $T/runs \
  --out $C/average --actor average > $C/average.log 2>&1; echo "average rc=$? $(( $(date +%s)-s )) s" >> $C/queue.log
s=$(date +%s)
python eval.py --checkpoint $T/runs/jaco-td3-td3-s1000x5-2000000 --json $C/partners_selfplay.json > $C/partners_selfplay.log 2>&1
echo "partners selfplay rc=$? $(( $(date +%s)-s )) s" >> $C/queue.log
s=$(date +%s)
python eval.py --checkpoint $T/runs/jaco-td3-td3-avg-s0x3-2000000 $T/runs/jaco-td3-ltd3-avg-s0x3-2000000 \
  $T/runs/jaco-td3-ltd3-adv-avg-s0x3-6000000 --receiver $O/runs/jaco-td3-td3-s1000x5-2000000 \
  --json $C/new_caregivers_old_partners.json > $C/new_old.log 2>&1; echo "new x old rc=$? $(( $(date +%s)-s )) s" >> $C/queue.log
s=$(date +%s)
python eval.py --checkpoint $O/runs/jaco-td3-td3-avg-s0x3-2000000 $O/runs/jaco-td3-ltd3-avg-s0x3-2000000 \
  $O/runs/jaco-td3-ltd3-adv-avg-s0x3-6000000 --receiver $T/runs/jaco-td3-td3-s1000x5-2000000 \
  --json $C/old_caregivers_new_partners.json > $C/old_new.log 2>&1; echo "old x new rc=$? $(( $(date +%s)-s )) s" >> $C/queue.log
echo DONE >> $C/queue.log
