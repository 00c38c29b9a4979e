"""Does one pairing's episode depend on the batch it is evaluated in (CPU)? Same policies, same keys."""
import json, sys
import numpy as np
from mjx_assist.evaluation import Engine, LoadedRun, Pairing, episode_key

run = LoadedRun(sys.argv[1])
env = run.env
p = lambda s: Pairing(run, s, run, s, episode_key(0, s))
E = 2
alone = Engine(env, E).run([p(0)], record=True)[0]
batch = Engine(env, E).run([p(0), p(1), p(2)], record=True)[0]
out = {"return_alone": alone["return"].tolist(), "return_batch": batch["return"].tolist()}
qa = np.stack([np.asarray(s.data.qpos) for s in alone["states"]])
qb = np.stack([np.asarray(s.data.qpos) for s in batch["states"]])
d = np.abs(qa - qb).max(axis=tuple(range(1, qa.ndim)))
first = int(np.argmax(d > 0)) if (d > 0).any() else None
out.update(first_differing_step=first, max_dq_by_step=[float(x) for x in d[:: max(1, len(d) // 20)]],
           max_dq_step1=float(d[0]), max_dq_end=float(d[-1]))
# the first step's actions: are the policies' outputs already different?
print(json.dumps(out, indent=1))
