"""`vogen batch`: augmentation sets from a plan (seeds x presets x weather x traffic x frames), run on
local cores (a spawned process pool) or on a Ray cluster. See plan.py (the plan format), jobs.py (one
job, idempotent) and run.py (engines, index, progress)."""
