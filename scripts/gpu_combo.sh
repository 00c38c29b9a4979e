#!/usr/bin/env bash
# One lease for two jobs: the Jaco protocol (issue 20) and the Warp-vs-JAX env benchmark (issue 22, SPECS below,
# about 4 min). By default the benchmark runs between the protocol's training and its evaluation: the runs'
# checkpoints and the benchmark come back first, and the evaluation can be redone on CPU from the checkpoints.
# FIRST=bench runs the benchmark before everything (a short lease: its bounded minutes first, then what
# training finishes in the rest; a run cut off is trained again by a later lease).
# Copy the job files and this one to .whl/ (the code to benchmark in .whl/warpcode) and start with
#   bash .whl/gpu_lease.sh start .whl/gpu_combo.sh 5   (then the calls gpu_impl_bench.sh names: .wp/p1, .wp/p2)
# JOB=td3ab: issue 23's TD3 A/B (gpu_td3_ab.sh) instead of training the protocol's runs, then the benchmark,
# then the protocol on its TD3-TD3 and TD3-LTD3 rows, which the A/B's landed and ltd3 arms are (carry the
# partners' policies in .whl/runs/: docs/robustness.md says where git keeps them), with only the per-pairing
# half of the evaluation benchmark.
export SPECS=${SPECS:-jax warp:8192}
if [ "${JOB:-}" = td3ab ]; then
  NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh
  ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh
  METHODS=${METHODS:-td3-td3 td3-ltd3} BENCH_ARGS=--no-all bash /tmp/whl/gpu_protocol_jaco.sh
elif [ "${FIRST:-}" = bench ]; then
  ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh
  bash /tmp/whl/gpu_protocol_jaco.sh
else
  MID="ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh" bash /tmp/whl/gpu_protocol_jaco.sh
fi
