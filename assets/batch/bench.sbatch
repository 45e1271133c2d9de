#!/bin/bash
#SBATCH --job-name=vkshade-bench
#SBATCH --array=0-3
#SBATCH --exclusive
#SBATCH --output=bench-%A_%a.log
# `sbatch bench.sbatch [sweep flags]`, e.g. `sbatch bench.sbatch --quick`: task I of 4 runs
# share I of the sweep into shard-I/; then `bench --merge shard-0 shard-1 shard-2 shard-3`.
# --exclusive: one bench per node, since two would time each other's load; a merge refuses
# shards of different machines, so submit to a partition of identical nodes.
bench --shard $SLURM_ARRAY_TASK_ID/4 --out shard-$SLURM_ARRAY_TASK_ID "$@"
