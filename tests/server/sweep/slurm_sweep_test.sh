#!/usr/bin/env bash
# A sweep through a real Slurm (scripts/slurm-local: one node, this machine):
# 2 tuning scenes x push,lift x 2 seeds x 20 interactions. One push task is
# cancelled halfway (scancel: SIGTERM); lift's array is then cancelled by its
# failed dependency; --collect resumes the push task from its store and runs
# the lifts, and the outputs must be those of the same experiment run locally,
# byte for byte. Exit 77 (skipped, saying why) where Slurm cannot start.
#
#   slurm_sweep_test.sh AFFMAP_BINARY SOURCE_DIR
set -uo pipefail
affmap=$1
source_dir=$2
work=$(mktemp -d /tmp/affmap-slurm-test.XXXXXX)
cluster=$work/cluster
failures=0

cleanup() {
  if [ -n "${SLURM_CONF:-}" ]; then scancel --user=root >/dev/null 2>&1 || true; fi
  "$source_dir/scripts/slurm-local" stop "$cluster" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
check() { local what=$1; shift; if "$@"; then echo "ok: $what"; else fail "$what"; return 1; fi; }

# Waits up to $1 seconds for the command that follows to succeed.
wait_for() {
  local seconds=$1; shift
  local until=$((SECONDS + seconds))
  while ((SECONDS < until)); do "$@" && return 0; sleep 0.5; done
  return 1
}

started=$("$source_dir/scripts/slurm-local" start "$cluster" 2>&1)
rc=$?
if [ $rc -eq 2 ]; then echo "skipped: $started"; exit 77; fi
if [ $rc -ne 0 ]; then echo "FAIL: scripts/slurm-local start: $started"; exit 1; fi
export SLURM_CONF=$cluster/slurm.conf
export TMPDIR=$work/scratch  # the tasks' stores: this test's own "node-local" disk
mkdir -p "$TMPDIR"

sweep=(--scenes tuning:1-2 --affordances push,lift --replications 2 --iterations 20)

# --- bad input is refused, naming what is wrong, and leaves nothing behind
out=$("$affmap" experiment --executor slurm "${sweep[@]}" 2>&1)
check "--executor slurm without --work is refused" grep -q -- "needs --work DIR" <<<"$out"
out=$("$affmap" experiment --executor slurm "${sweep[@]}" --work "$work/bad" --sbatch=--array=1-3 2>&1)
check "an sbatch option affmap sets itself is refused" grep -q -- "--array=1-3 is set by affmap itself" <<<"$out"
out=$("$affmap" experiment --progress "$work/nothing" 2>&1)
check "--progress of a folder without a sweep says so" grep -q -- "no sweep there" <<<"$out"

# --- the dry run prints the scripts and submits nothing
out=$("$affmap" experiment --executor slurm "${sweep[@]}" --work "$work/dry" --dry-run --partition local \
  --time 0:30:00 2>&1)
check "the dry run prints the push array of 4 tasks" grep -q -- "#SBATCH --array=0-3" <<<"$out"
check "the dry run's lift waits for push" grep -q -- "--dependency=afterok:\$push_job --kill-on-invalid-dep=yes" <<<"$out"
check "the dry run passes --partition and --time" grep -q -- "#SBATCH --time=0:30:00" <<<"$out"
check "the dry run submits nothing" test -z "$(squeue -h)"

# --- the same experiment, locally, for comparison
"$affmap" experiment "${sweep[@]}" --out "$work/local" --jobs 2 >"$work/local.log" 2>&1 ||
  { fail "the local experiment failed: $(tail -n 5 "$work/local.log")"; exit 1; }

# --- on Slurm, with push task 0 cancelled halfway
"$affmap" experiment --executor slurm "${sweep[@]}" --work "$work/sweep" --sync-every 4 >"$work/submit.log" 2>&1 ||
  { fail "submitting failed: $(cat "$work/submit.log")"; exit 1; }
check "two stages are submitted" test "$(grep -c '^stage ' "$work/submit.log")" -eq 2
push_job=$(sed -n 's/^stage push: job \([0-9]*\).*/\1/p' "$work/submit.log")
metrics=$work/sweep/scenes/tuning-1/push/rep1/metrics.csv
rows() { [ -f "$metrics" ] && [ "$(grep -c '^[0-9]' "$metrics")" -ge "$1" ]; }
check "push task 0 reaches iteration 8" wait_for 240 rows 8
scancel "${push_job}_0"
queue_empty() { [ -z "$(squeue -h)" ]; }
check "the queue empties (push done, lift cancelled by its dependency)" wait_for 600 queue_empty
"$affmap" experiment --progress "$work/sweep" >"$work/progress.txt" 2>&1
cat "$work/progress.txt"
check "progress shows the cancelled task stopped, not finished" grep -Eq '^0 +tuning-1 +push +1 +1 +stopped' "$work/progress.txt"
check "progress shows the lifts never ran" test "$(grep -c 'never ran' "$work/progress.txt")" -eq 4
stopped_at=$(grep -E '^0 ' "$work/progress.txt" | awk '{print $7}' | cut -d/ -f1)
check "the stopped task kept its iterations (${stopped_at:-none} of 20)" test "${stopped_at:-0}" -ge 8 -a "${stopped_at:-20}" -lt 20

"$affmap" experiment --collect "$work/sweep" --jobs 2 --db "$work/lab.db" >"$work/collect.log" 2>&1 ||
  fail "--collect failed: $(tail -n 5 "$work/collect.log")"
check "the collection resumed the cancelled task from its store" \
  grep -q "task 0 (tuning-1 push rep1): resuming at iteration $((stopped_at + 1))" "$work/collect.log"
for f in pooled.csv pooled_summary.csv push/pooled_curves.csv lift/pooled_curves.csv \
  scenes/tuning-1/summary.csv scenes/tuning-2/summary.csv scenes/tuning-1/push/rep1/samples.csv \
  scenes/tuning-2/lift/rep2/samples.csv scenes/tuning-1/affordances.ply scenes/tuning-2/push/best.json; do
  if [ "$f" = scenes/tuning-2/push/best.json ]; then
    # run.json holds timings; the model and the figures must be the same.
    same() { python3 - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
sys.exit(0 if a.get("model") == b.get("model") and a.get("iterations") == b.get("iterations") else 1)
PY
    }
    check "best.json's model is the local one" same "$work/sweep/$f" "$work/local/$f"
  else
    if ! check "$f is the local experiment's, byte for byte" cmp -s "$work/sweep/$f" "$work/local/$f"; then
      diff "$work/sweep/$f" "$work/local/$f" | head -n 12
    fi
  fi
done
if [ $failures -ne 0 ]; then  # which task's figures differ (timings aside)
  for m in $(cd "$work/local" && find scenes -name metrics.csv | sort); do
    cmp -s <(cut -d, -f1-9 "$work/sweep/$m") <(cut -d, -f1-9 "$work/local/$m") || {
      echo "differs: $m"; diff <(cut -d, -f1-9 "$work/sweep/$m") <(cut -d, -f1-9 "$work/local/$m") | head -n 6; }
    s=${m%metrics.csv}samples.csv
    cmp -s "$work/sweep/$s" "$work/local/$s" || echo "differs: $s"
  done
  grep -h "resuming\|warn\|error" "$work/collect.log" | head -n 10
fi
"$affmap" runs --db "$work/lab.db" list >"$work/lab.txt" 2>&1
check "the lab's store holds the sweep's 8 runs, finished" test "$(grep -c ' finished ' "$work/lab.txt")" -eq 8
out=$("$affmap" runs --db "$work/lab.db" import "$work/sweep/stores/tuning-1/push-rep1.db" 2>&1)
check "importing a task's store again skips its run" grep -q "was imported before as run" <<<"$out"
rows_of() { grep -c '^[0-9]' "$1"; }
check "the resumed task's metrics.csv has 20 rows, none twice" test "$(rows_of "$metrics")" -eq 20
check "nothing of SQLite's in the sweep's folder but the copies" \
  test -z "$(find "$work/sweep" -name '*.db-wal' -o -name '*.db-shm')"

if [ $failures -ne 0 ]; then echo "$failures checks failed"; exit 1; fi
echo "all checks passed"
