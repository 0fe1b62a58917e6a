#!/usr/bin/env bash
# Side-by-side: the LAMMPS reference column and the same scene in repose, interleaved in one
# run (LAMMPS 1 rank, repose 1 thread, LAMMPS 2 ranks, repose 2 threads), so the ratios are
# measured on the same machine state. Needs LAMMPS from PyPI (see benches/lammps/README.md):
#   LAMMPS_VENV=/path/to/venv benches/compare_lammps.sh
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${LAMMPS_VENV:?set LAMMPS_VENV to the venv holding lammps[mpi]}
export LD_LIBRARY_PATH=$venv/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} OMP_NUM_THREADS=1
lmp=$(ls "$venv"/lib/python3*/site-packages/lammps/lmp)
cargo build --release --quiet
out=$(mktemp -d)
for np in 1 2; do
  (cd benches/lammps && if [ "$np" = 1 ]; then "$lmp" -in settle_clumps.in -log "$out/lammps_np$np.log" -screen none;
   else "$venv/bin/mpiexec" -np 2 "$lmp" -in settle_clumps.in -log "$out/lammps_np$np.log" -screen none; fi)
  loop=$(awk '/^Loop time/ {t=$4} END {print t}' "$out/lammps_np$np.log")
  echo "LAMMPS $np rank(s): loop time $loop s, $(python3 -c "print('%.3e' % (20000*20000/$loop))") sphere-steps/s"
  ./target/release/repose bench engine --scene lammps --threads "$np" --json > "$out/repose_t$np.json"
  python3 -c "import json; t=json.load(open('$out/repose_t$np.json'))[0]; print('repose %d thread(s): %.1f s, %.3e sphere-steps/s, ratio %.2f' % (t['threads'], t['wall_s'], t['sphere_steps_per_s'], t['sphere_steps_per_s']*$loop/(20000*20000)))"
done
echo "logs in $out"
