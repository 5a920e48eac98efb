"""`vogen batch`: augmentation sets from a plan (seeds x presets x weather x traffic x frames), run on
local cores (a spawned process pool) or on a Ray cluster, resumable: a rerun after any interruption
writes the bytes an uninterrupted run writes.

    plan.py        the plan format, expanded to jobs and their sequences
    validate.py    checks before anything runs; the --dry-run listing and cost estimate
    output.py      the output folder: its state, lock, index.csv, splits.yaml, batch.yaml
    jobs.py        one job (a clean render and its weather variants), idempotent
    pool.py        the local engine (spawned worker processes)
    ray_engine.py  the Ray engine (Ray is imported only there, when it is used)
    progress.py    what the engines report; the progress bar
    run.py         run_batch: the above in order, returning a BatchResult
"""
