#!/usr/bin/env bash
# stplace over MPI ranks. A sweep: the files are the same bytes with 1, 2, 3 and more ranks
# than cases as on one process, and a sweep whose rank is killed mid-run completes on the
# rerun with the same bytes again. evaluate --mpi-replications: the same JSON as one process
# on 1, 2, 3 and more ranks than replications; optimize --mpi-replications likewise (the wall
# time aside); bad input gets status 2 and one message. Usage: test_mpi.sh STPLACE SOURCE_DIR
# MPIEXEC
set -euo pipefail
stplace="$1" source="$2" mpiexec="$3"
sweep="$source/tests/data/sweeps/small_optimize.json"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
same() {  # the result files of two folders, byte for byte
  for f in cases.jsonl cases.csv summary.json index.html; do
    cmp -s "$1/$f" "$2/$f" || { echo "FAIL: $1/$f differs from $2/$f"; exit 1; }
  done
}
"$stplace" sweep "$sweep" --out "$work/one" --threads 1 >/dev/null
test "$(wc -l < "$work/one/cases.jsonl")" -eq 8
for n in 1 2 3 10; do
  "$mpiexec" -n "$n" "$stplace" sweep "$sweep" --out "$work/n$n" --threads 1 >/dev/null
  same "$work/one" "$work/n$n"
  echo "ranks $n: the same files"
done

# A case is the optimize run of its problem: case 5 (ltan_h 10.5, fov_deg 24) by hand.
"$stplace" optimize "$source/problems/sso500_imager.json" --json --threads 1 \
  --set simulation.replications=4 --set simulation.duration_s=43200 \
  --set orbit.ltan_h=10.5 --set trackers.0.fov_deg=24 --max-evals 150 --starts 2 > "$work/by_hand.json"
python3 - "$work/one/cases.jsonl" "$work/by_hand.json" <<'EOF'
import json, sys
case = [json.loads(l) for l in open(sys.argv[1])][5]
alone = json.load(open(sys.argv[2]))
assert case["values"] == {"orbit.ltan_h": 10.5, "fov_deg": 24}, case["values"]
assert case["measures"]["objective"] == alone["objective"], (case["measures"], alone["objective"])
assert case["measures"]["validation_objective"] == alone["validation"]["objective"]
print("case 5 is the optimize run of its problem:", alone["objective"])
EOF

# A worker killed mid-run: mpirun ends the job; the journal keeps every finished case.
"$mpiexec" -n 3 "$stplace" sweep "$sweep" --out "$work/killed" --threads 1 >/dev/null 2>&1 &
job=$!
for _ in $(seq 1 600); do
  [[ -s "$work/killed/cases.jsonl" ]] && break
  sleep 0.05
done
victim=""
for pid in $(pgrep -f "stplace sweep $sweep --out $work/killed" || true); do
  # rank 0 is the process that holds the journal open; kill another
  if ! ls -l "/proc/$pid/fd" 2>/dev/null | grep -q cases.jsonl; then
    if [[ "$(cat /proc/$pid/comm 2>/dev/null)" == stplace ]]; then victim=$pid; break; fi
  fi
done
# The rank may have finished between the look and the kill (a fast job): not a failure.
if [[ -n "$victim" ]]; then kill -9 "$victim" 2>/dev/null || victim=""; fi
wait "$job" && echo "note: the job finished before a rank could be killed" || true
kept=$(grep -c '"case"' "$work/killed/cases.jsonl" || true)
echo "killed rank ${victim:-none}; the journal kept $kept of 8 cases"
"$stplace" sweep "$sweep" --out "$work/killed" --threads 1 >/dev/null
same "$work/one" "$work/killed"
echo "rerun after the kill: the same files"

# evaluate --mpi-replications: replication blocks counted on every rank, finished on rank 0.
for problem in sso500_knowledge.json agile_imager_slews.json sso500_datasheet.json; do
  "$stplace" evaluate "$source/problems/$problem" --json > "$work/alone.json"
  for n in 1 2 3 20; do
    "$mpiexec" -n "$n" "$stplace" evaluate "$source/problems/$problem" --json --threads 1 \
      --mpi-replications > "$work/spread.json"
    cmp -s "$work/alone.json" "$work/spread.json" || { echo "FAIL: $problem on $n ranks"; exit 1; }
  done
  echo "evaluate --mpi-replications $problem: the same JSON on 1, 2, 3 and 20 ranks"
done

# Bad input under mpirun: exit status 2, and the message once (rank 0's), not once a rank.
printf '{"orbit": {"altitude_km": -5}}' > "$work/bad.json"
for command in evaluate optimize sweep; do
  status=0
  extra=()
  [[ $command != sweep ]] && extra=(--mpi-replications)
  "$mpiexec" -n 3 "$stplace" "$command" "$work/bad.json" "${extra[@]}" > /dev/null \
    2> "$work/bad.err" || status=$?
  test "$status" -eq 2 || { echo "FAIL: $command on bad input under mpirun: status $status"; exit 1; }
  said=$(grep -c "stplace: error" "$work/bad.err" || true)
  test "$said" -eq 1 || { echo "FAIL: $command: the error said $said times"; cat "$work/bad.err"; exit 1; }
done
echo "bad input under mpirun: status 2, the error said once"

# optimize --mpi-replications: rank 0 searches, every rank counts its block of each
# evaluation's replications and of the validation's; the same result as one process (the
# wall time aside) on 1, 2, 3 and more ranks than replications.
no_wall() { python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); d.pop("wall_s"); print(json.dumps(d, sort_keys=True))' "$1"; }
for problem in sso500_devices.json sso500_knowledge.json; do
  "$stplace" optimize "$source/problems/$problem" --json --threads 1 --max-evals 80 \
    > "$work/alone.json" 2>/dev/null
  no_wall "$work/alone.json" > "$work/alone.txt"
  for n in 1 2 3 20; do
    "$mpiexec" -n "$n" "$stplace" optimize "$source/problems/$problem" --json --threads 1 \
      --max-evals 80 --mpi-replications > "$work/spread.json" 2>/dev/null
    no_wall "$work/spread.json" > "$work/spread.txt"
    cmp -s "$work/alone.txt" "$work/spread.txt" || { echo "FAIL: optimize $problem on $n ranks"; exit 1; }
  done
  echo "optimize --mpi-replications $problem: the same result on 1, 2, 3 and 20 ranks"
done

# A sweep that rank 0 refuses before handing out a case (an --out that is a file, a folder
# another sweep holds): status 2, and the workers told to stop (they waited for ever before).
mkdir -p "$work/held" && : > "$work/a_file"
set +e
timeout 60 "$mpiexec" -n 3 "$stplace" sweep "$sweep" --out "$work/a_file" > /dev/null 2> "$work/err.txt"
status=$?
set -e
[[ $status -eq 2 ]] || { echo "FAIL: a refused sweep under mpirun exited $status (124: a hang)"; cat "$work/err.txt"; exit 1; }
grep -q "is a file, not a folder" "$work/err.txt" || { echo "FAIL: no message"; exit 1; }
echo "a sweep refused by rank 0 under mpirun: status 2, no rank left waiting"
