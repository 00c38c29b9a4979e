# what ran on the card from 12:42:50 UTC, after JOB=next20's part A was stopped (see README.md)
cd /tmp/wcode; export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.8 JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
R=/tmp/res; mkdir -p $R/nodet $R/at0
W="--method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.03125 --fused-agents"
b() { local d=$1 n=$2; shift 2; python -m mjx_assist.studies.bench_train --robot jaco --num-seeds 3 --repeats 2 --epochs 2 --out $d/bench_train.jsonl "$@" > $d/bench_train_$n.log 2>&1; echo "$(date +%T) t8 $d $n rc=$?" >> $R/queue.log; }
N=--no-deterministic-ops
b $R ppo --method ppo-lppo-adv
b $R/nodet ppo --method ppo-lppo-adv $N
b $R widefuse $W
b $R/nodet widefuse $W $N
XLA_FLAGS=--xla_gpu_autotune_level=0 b $R/at0 ppo --method ppo-lppo-adv $N
b $R td3 --method td3-td3
b $R/nodet td3 --method td3-td3 $N
XLA_FLAGS=--xla_gpu_autotune_level=0 b $R/at0 widefuse $W $N
b $R wide64fuse --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents
touch $R/DONE
