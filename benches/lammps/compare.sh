#!/bin/sh
# One job: mesodem (1 and 2 threads) and LAMMPS (BPM, then unbonded Hookean) on the same
# disks, 2,000 steps each. Usage, from the repository root:
#   benches/lammps/compare.sh DIR [LMP]
# DIR receives the packing (written by the example: seeded random 25,000 disks); LMP is the
# LAMMPS executable (default `lmp`; with the PyPI wheel, LD_LIBRARY_PATH must find its MPI).
# MESODEM_BIN is the example binary (default target/release/examples/packing_throughput);
# MESODEM_BEFORE, when set, is a second build of it run right after, for a same-job A/B.
set -eu
dir=$1
lmp=${2:-lmp}
steps=${STEPS:-2000}
here=$(cd "$(dirname "$0")" && pwd)
bin=${MESODEM_BIN:-target/release/examples/packing_throughput}
date -u
"$bin" --steps 0 --write "$dir" > /dev/null
cp "$here/in.bpm" "$here/in.hooke" "$dir/"
echo "== mesodem, flat joint N_r = 2 on every touching pair"
"$bin" --packing "$dir/disks.txt" --steps "$steps"
if [ -n "${MESODEM_BEFORE:-}" ]; then
    echo "== mesodem before ($MESODEM_BEFORE), same packing"
    "$MESODEM_BEFORE" --packing "$dir/disks.txt" --steps "$steps"
fi
cd "$dir"
echo "== LAMMPS bpm/rotational on the same bonds"
OMP_NUM_THREADS=1 "$lmp" -in in.bpm -var steps "$steps" -log none | grep -E "Loop time|^(Pair|Bond|Neigh|Modify) "
echo "== LAMMPS granular hooke, no bonds"
OMP_NUM_THREADS=1 "$lmp" -in in.hooke -var steps "$steps" -log none | grep -E "Loop time|^(Pair|Neigh|Modify) |builds"
date -u
