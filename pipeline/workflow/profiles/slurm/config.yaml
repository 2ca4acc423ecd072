# Snakemake 7 profile for a Slurm cluster: each trial is one sbatch job with
# the rule's threads, memory and run time (pipeline/workflow/Snakefile, and
# README.md beside this file for the measured figures); the summary runs where
# snakemake runs (it is a local rule). Use it from the session's folder on a
# login node:
#
#   snakemake -s DLTSYNC/pipeline/workflow/Snakefile --profile DLTSYNC/pipeline/workflow/profiles/slurm
#
# The account and partition come from the environment (sbatch's own
# SBATCH_ACCOUNT and SBATCH_PARTITION), or add --account=... and
# --partition=... to the sbatch line below. Set bigger trials' memory and run
# time with --config mem_mb=... runtime_min=...
cluster: >-
  mkdir -p logs/slurm &&
  sbatch
  --parsable
  --job-name=dltsync-{rule}-{wildcards.trial}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}M
  --time={resources.runtime}
  --output=logs/slurm/{rule}-{wildcards.trial}-%j.log
cluster-cancel: scancel
# A run keeps 1.5-1.7 cores busy (decoding beside digitising): give it 2.
set-threads:
  - trial=2
# Jobs in the queue at once.
jobs: 100
# The cluster's shared file system may show a job's outputs late.
latency-wait: 120
# A trial that failed is a row of the summary, not an error; a job that
# Slurm killed (time, memory) is retried once, then reported by snakemake.
restart-times: 1
keep-going: true
rerun-incomplete: true
printshellcmds: true
