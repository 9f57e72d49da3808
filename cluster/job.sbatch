#!/bin/bash
# One vdwgran state point as one Slurm job: the template cluster/slurm-run fills in and submits
# (as RUNDIR.slurm/job.sh). {{NAME}} fields come from the scene (threads, memory, time limit)
# and from the VDWGRAN_* variables (partition, account, ...); an #SBATCH line whose field is
# empty is dropped. To add what your site needs (--qos, --constraint, module load ...), copy this
# file, edit the copy and point VDWGRAN_SLURM_TEMPLATE at it; keep the body below as it is.
#SBATCH --job-name={{JOB_NAME}}
#SBATCH --partition={{PARTITION}}
#SBATCH --account={{ACCOUNT}}
#SBATCH --qos={{QOS}}
#SBATCH --time={{TIME}}
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task={{THREADS}}
#SBATCH --mem={{MEM}}
#SBATCH --chdir={{WORK_DIR}}
#SBATCH --output=slurm-%j.out
#SBATCH --open-mode=append
# Preempted or failed nodes: Slurm may requeue the job; it then continues from the checkpoint.
#SBATCH --requeue
# SIGTERM to this script {{SIGNAL_SECONDS}} s before the time limit: vdwgran writes its
# checkpoint and exits 143; cluster/slurm-run then submits the next job with --resume.
#SBATCH --signal=B:TERM@{{SIGNAL_SECONDS}}

set -u
run_dir={{RUN_DIR}}
resume=()
if [ -f "$run_dir/checkpoint.h5" ]; then
  resume=(--resume)
else
  rm -rf "$run_dir" && mkdir -p "$run_dir"
fi
echo "$(date -u +%FT%TZ) job ${SLURM_JOB_ID} (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname):" \
  "${resume[*]:-from the start}"

# vdwgran runs as a child so this shell can pass on the signals Slurm sends it alone (B:TERM).
{{COMMAND}} -o "$run_dir" "${resume[@]}" &
child=$!
trap 'kill -TERM "$child" 2>/dev/null' TERM
trap 'kill -INT "$child" 2>/dev/null' INT
rc=0
wait "$child" || rc=$?
while kill -0 "$child" 2>/dev/null; do  # wait returned for a trapped signal: wait for the exit
  rc=0
  wait "$child" || rc=$?
done

echo "$(date -u +%FT%TZ) job ${SLURM_JOB_ID}: vdwgran exited with $rc"
printf '%s %s\n' "$SLURM_JOB_ID" "$rc" >status.tmp && mv -f status.tmp status
exit "$rc"
