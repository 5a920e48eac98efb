# The issue's minimal plan: 2 seeds x 2 weathers = 4 sequences (2 jobs: one clean render each,
# fog composited over it).
{presets: [town], seeds: [1, 2], weather: [{kind: clear}, {kind: fog, density: 50}], frames: 20}
