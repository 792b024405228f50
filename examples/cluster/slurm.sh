#!/bin/bash
# A btcs study on a Slurm cluster over MPI (docs/cluster.md).
#
# Build once on the cluster (with the site's MPI module loaded, or Debian's libopenmpi-dev
# and libclang-dev):
#     cargo build --release -p btcs-cli --features mpi
# then submit from the repository root:
#     sbatch examples/cluster/slurm.sh
# A job stopped by its time limit continues with the same script: it resumes from the
# study's checkpoint when there is one.
#SBATCH --job-name=btcs-study
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=04:00:00
#SBATCH --output=btcs-%j.log

set -euo pipefail
scenario=${SCENARIO:-examples/paper/bridge-zone-optimise.toml}
out=${OUT:-study}
resume=()
[ -f "$out/checkpoint.json" ] && resume=(--resume)

# One rank per node, one evaluation thread per core of the node; rank 0 also evaluates.
srun --mpi=pmix target/release/btcs optimise "$scenario" --out "$out" \
    --jobs "$SLURM_CPUS_PER_TASK" "${resume[@]}"
# Without srun's MPI support: mpirun -n "$SLURM_NTASKS" target/release/btcs optimise …
