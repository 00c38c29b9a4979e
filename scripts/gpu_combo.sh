#!/usr/bin/env bash
# One lease for two jobs: the Warp-vs-JAX benchmark and training throughput (issue 22, about 5 min), then the
# Jaco protocol's training, evaluation and table (issue 20) with what the lease has left.
# Copy the three job files and this one to .whl/ and start with
#   bash .whl/gpu_lease.sh start .whl/gpu_combo.sh 5   (then the calls gpu_impl_bench.sh names)
NO_DONE=1 bash .whl/gpu_impl_bench.sh
bash .whl/gpu_protocol_jaco.sh
