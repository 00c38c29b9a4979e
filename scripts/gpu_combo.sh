#!/usr/bin/env bash
# One lease for two jobs: the Jaco protocol (issue 20) and the Warp-vs-JAX env benchmark (issue 22, SPECS below,
# about 4 min). The benchmark runs between the protocol's training and its evaluation: the runs' checkpoints and
# the benchmark come back first if the lease ends early; the evaluation can be redone on CPU from the checkpoints.
# Copy the job files and this one to .whl/ (the code to benchmark in .whl/warpcode) and start with
#   bash .whl/gpu_lease.sh start .whl/gpu_combo.sh 5   (then the calls gpu_impl_bench.sh names: .wp/p1, .wp/p2)
export SPECS=${SPECS:-jax warp:8192}
MID="ENV_ONLY=1 NO_DONE=1 bash .whl/gpu_impl_bench.sh" bash .whl/gpu_protocol_jaco.sh
