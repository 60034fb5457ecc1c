#!/usr/bin/env bash
# slurm_sweep.sh - a cranesim sweep over several nodes of a SLURM cluster:
# one MPI rank per node, OpenMP threads on the node's cores.  Build first
# with `make MPI=1` (./cranesim is then the MPI build), on a file system the
# nodes share; rank 0 writes the results folder.  A job that times out or
# is requeued continues where it stopped (--resume when the folder exists).
#   sbatch scripts/slurm_sweep.sh STUDY.ini OUT_DIR
#   sbatch --nodes=8 --time=24:00:00 scripts/slurm_sweep.sh studies/sweep_mass_rope.ini results/sweep
#SBATCH --job-name=cranesim
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --output=cranesim-%j.log
set -eu
study=${1:?usage: sbatch scripts/slurm_sweep.sh STUDY.ini OUT_DIR}
out=${2:?usage: sbatch scripts/slurm_sweep.sh STUDY.ini OUT_DIR}
threads=${SLURM_CPUS_PER_TASK:-$(nproc)}
export OMP_NUM_THREADS=$threads OMP_PROC_BIND=close OMP_PLACES=cores
args=(run "$study" --threads "$threads" --out "$out")
[ -f "$out/manifest.ini" ] && args+=(--resume)
# the case scratch folders of ranks > 0 go to node-local storage
export TMPDIR=${SLURM_TMPDIR:-${TMPDIR:-/tmp}}
# srun starts the ranks (use `mpirun -n $SLURM_NTASKS` where srun has no
# MPI support); --cpus-per-task threads each
srun --cpus-per-task="$threads" ./cranesim "${args[@]}"
