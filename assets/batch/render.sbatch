#!/bin/bash
#SBATCH --job-name=vkshade
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --output=render-%A_%a.log
# `sbatch render.sbatch` in the folder holding jobs.toml: task I of 8 renders the images k
# with k mod 8 = I and skips those already whole. The 8 in --shard is the array's size, not
# $SLURM_ARRAY_TASK_COUNT, so `sbatch --array=5 render.sbatch` reruns task 5 alone.
export LP_NUM_THREADS=$SLURM_CPUS_PER_TASK   # lavapipe's render threads: the task's cores
render --batch jobs.toml --shard $SLURM_ARRAY_TASK_ID/8
