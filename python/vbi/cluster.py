"""The assessment's large work on a Ray cluster.

The unit of work is the passage (bridge model × train × speed × vehicle model × time step): pure,
a function of its inputs, stored in the assessment's passage cache (a directory every node sees,
each record keyed by all its inputs and this build's sources, written atomically). A distributed
assessment is then two steps:

1. `plan` lists the passages the assessment will need — every train of the mix at its catalogue
   speed, at the speed grid's speeds (both rounds of refinement, so that the grid never waits),
   and under each of the frame's bounds — and `run` fans them out as Ray tasks (`batch` passages
   a task, so that a task's overhead stays small beside its work), each task computing the
   passages its cache lacks. Ray retries a task whose worker died; a half-written record cannot
   exist (temporary name, then rename), so a retried task finds the cache as it left it.
2. `vbi.assess(..., cache=the same directory)` then finds every passage cached and reduces them —
   damage, bounds, sensitivity, Monte Carlo — with the same library functions as a single-process
   run: the same numbers, bit for bit.

Each worker builds a bridge once per process (the modes of a 3D frame take seconds) and keeps it.
Rayon's threads inside a task are limited to the task's CPUs (`RAYON_NUM_THREADS`).
"""
import hashlib
import json
import os
import time

import vbi

_BRIDGES = {}


def plan(kind="3d", frame=None, mix="standard", speed_cov=0.05, bounds=True, model="3dof", step=1e-3, beam=None):
    """The work items of an assessment: dicts with `kind`, `frame` (the frame's text or None),
    `beam` (a 2D beam's dict or None), `bound` (a bound's name or None), `train`, `speed_factor`,
    `model`, `step`."""
    text = frame.text() if frame is not None else (vbi.Frame().text() if kind == "3d" else None)
    trains = [t for t, _ in vbi.mix(mix)]
    speeds = [1.0] + (vbi.planned_speeds(speed_cov) if speed_cov > 0 else [])
    base = dict(kind=kind, frame=text, beam=beam, model=model, step=step)
    items = [dict(base, bound=None, train=t, speed_factor=f) for f in speeds for t in trains]
    if bounds and kind == "3d":
        for b in vbi.Frame(text=text).bounds():
            items += [dict(base, bound=b, train=t, speed_factor=1.0) for t in trains]
    return items


def _bridge(kind, text, beam, bound, workdir):
    key = (kind, hashlib.sha256((text or "").encode()).hexdigest(), beam, bound)
    if key not in _BRIDGES:
        frame = vbi.Frame(text=text, name="<cluster frame>") if text is not None else None
        b = json.loads(beam) if beam is not None else None
        _BRIDGES[key] = vbi.Bridge(kind, frame=frame, bound=bound, workdir=workdir, beam=b)
    return _BRIDGES[key]


def run_items(items, cache, workdir=None):
    """Compute the items the cache lacks (in this process); returns how many were done."""
    workdir = workdir or os.path.join(cache, ".work", str(os.getpid()))
    groups = {}
    for it in items:
        beam = json.dumps(it["beam"], sort_keys=True) if it.get("beam") is not None else None
        groups.setdefault((it["kind"], it["frame"], beam, it["bound"], it["model"], it["step"]), []).append(
            (it["train"], it["speed_factor"]))
    n = 0
    for (kind, text, beam, bound, model, step), todo in groups.items():
        n += _bridge(kind, text, beam, bound, workdir).run_passages(todo, cache, model=model, step=step)
    return n


def run(items, cache, batch=4, progress=None, address=None, cpus_per_task=1, max_retries=3):
    """Fan `items` out over a Ray cluster (`address`: an existing cluster, or None: the one this
    process is connected to, else a local one started here), `batch` items a task; `progress(done,
    total)` after each finished task. Returns the number of passages done."""
    import ray

    if not ray.is_initialized():
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
    task = ray.remote(num_cpus=cpus_per_task, max_retries=max_retries,
                      runtime_env={"env_vars": {"RAYON_NUM_THREADS": str(cpus_per_task)}})(run_items)
    cache = os.path.abspath(cache)
    os.makedirs(cache, exist_ok=True)
    pending = [task.remote(items[i:i + batch], cache) for i in range(0, len(items), batch)]
    total, done, n = len(pending), 0, 0
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        n += sum(ray.get(ready))
        done += len(ready)
        if progress:
            progress(done, total)
    return n


def assess(kind="3d", frame=None, mix="standard", cache=None, batch=4, progress=None, address=None, **options):
    """`vbi.assess` with its passages computed on a Ray cluster first (`run` over `plan`); the
    options are `vbi.assess`'s. Returns (the assessment, seconds of the distributed step)."""
    if cache is None:
        raise ValueError("vbi.cluster.assess needs a cache directory every node sees")
    speed_cov = options.get("speed_cov", 0.05) if options.get("monte_carlo", True) else 0.0
    items = plan(kind, frame, mix, speed_cov=speed_cov, bounds=options.get("bounds", True), beam=options.get("beam"))
    t0 = time.time()
    run(items, cache, batch=batch, progress=progress, address=address)
    t = time.time() - t0
    return vbi.assess(kind, frame=frame, mix=mix, cache=cache, **options), t
