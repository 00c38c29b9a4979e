#!/usr/bin/env bash
# gpu-lease.sh (shared/scripts) that also returns the runs' policies: after every call, the newest checkpoint of
# each run under /tmp/runs without its training state (what evaluation reads), one $OUT/pol-<run>.tgz per run.
# What a call carries is copied to /tmp at once, where it outlives the call: .whl to /tmp/whl (the job files, the
# wheels, warpcode, runs) and warp-lang's parts (.wp/w1/part .. .wp/w4/part, gpu_prepare.sh) to /tmp/wp/w1.part ... On
# 2026-12-21 the parts carried by calls 2 and 3 were gone from the checkout when the job looked for them.
set -u
res=/tmp/res; mkdir -p "$res" /tmp/wp
for p in w1 w2 w3 w4; do
  [ -f ".wp/$p/part" ] && cp ".wp/$p/part" "/tmp/wp/$p.tmp" && mv "/tmp/wp/$p.tmp" "/tmp/wp/$p.part"
done
case "${1:-}" in
  start)
    rm -rf /tmp/whl && cp -r .whl /tmp/whl || exit 1
    # the wheels a staging call brought (gpu_prepare.sh's .whl0: they did not fit beside the checkout)
    if [ -d /tmp/whl0 ]; then cp /tmp/whl0/*.whl /tmp/whl/ || exit 1; fi
    # a compile cache an earlier machine returned (JC=1 below, saved as .whl/jc.tgz): a job restarted after its
    # machine was taken back loads its programs instead of compiling them again (same image and card kind)
    if [ -f /tmp/whl/jc.tgz ]; then mkdir -p /tmp/jaxcache && tar xzf /tmp/whl/jc.tgz -C /tmp && echo "jax cache restored"; fi
    python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target /tmp/site /tmp/whl/*.whl || exit 1
    setsid nohup bash "/tmp/whl/$(basename "$2")" > "$res/queue.out" 2>&1 < /dev/null &
    w=$3 ;;
  wait) w=$2 ;;
  *) echo "usage: gpu_lease.sh start JOBFILE WAIT | wait WAIT"; exit 2 ;;
esac
# runs carried by a later call (.runs/, scripts/gpu_prepare.sh: those that did not fit beside call 1's wheels)
if [ -d .runs ]; then mkdir -p /tmp/whl/runs && cp .runs/*.tgz /tmp/whl/runs/ && echo "runs added: $(ls .runs | tr '\n' ' ')"; fi
end=$((SECONDS + w))
while [ "$SECONDS" -lt "$end" ] && [ ! -f "$res/DONE" ]; do sleep 5; done
tar -czf "$OUT/res.tgz" -C /tmp res 2>/dev/null
# JC=1: the persistent compile cache too (under 16 MiB), for the restart above
if [ -n "${JC:-}" ] && [ -d /tmp/jaxcache ]; then tar -czf "$OUT/jc.tgz" -C /tmp jaxcache 2>/dev/null; fi
for d in /tmp/runs/*/; do
  [ -d "$d/checkpoints" ] || continue
  n=$(basename "$d"); c=$(ls "$d/checkpoints" | grep -E '^[0-9]+$' | sort -n | tail -1)
  # a run the job restored from what was carried in (/tmp/restored.txt, gpu_protocol_jaco.sh) is here already
  grep -qx "pol-$n" /tmp/restored.txt 2>/dev/null && continue
  [ -n "$c" ] && tar --exclude='*/carry' -czf "$OUT/pol-$n.tgz" -C /tmp "runs/$n/config.json" "runs/$n/metrics.csv" "runs/$n/checkpoints/$c" 2>/dev/null
  # a run whose job marked it (.older): its older checkpoints' policies too, in one file (a snapshot's spread;
  # a device call returns at most 8 files of 16 MiB: the 3 newest older ones)
  [ -f "$d/.older" ] || continue
  o=$(ls "$d/checkpoints" | grep -E '^[0-9]+$' | sort -n | grep -vx "$c" | tail -3 | sed "s|^|runs/$n/checkpoints/|")
  [ -n "$o" ] && tar --exclude='*/carry' -czf "$OUT/older-$n.tgz" -C /tmp $o 2>/dev/null
done
ls -la "$OUT" | tail -n +2
nvidia-smi --query-gpu=name,utilization.gpu,memory.used --format=csv,noheader
tail -n 30 "$res/queue.log" 2>/dev/null; tail -n 3 $res/queue.out 2>/dev/null
