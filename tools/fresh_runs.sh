#!/usr/bin/env bash
# Issue 16's proof of a suite that cannot flake: N runs of the README's test command, each in
# a fresh clone of one commit (no .hypothesis database; CI unset, so hypothesis explores new
# random examples as a user's run does), beside ../shared so the data tests run.
#
#   tools/fresh_runs.sh [COMMIT] [N] [PARALLEL]     # defaults: HEAD, 20, 1
#
# Run 1 installs into a new venv with the README's whole command (pip install ... && pytest);
# the others run `pytest` in their own fresh clone against that install (the same commit's
# package and plugin). PARALLEL > 1 runs that many clones at once (faster on idle cores, but
# it also loads the machine more than a user's run does). One line per run in
# $OUT/summary.txt (OUT defaults to /tmp/fresh-runs), each run's log beside it.
set -u
repo=$(cd "$(dirname "$0")/.." && pwd)
commit=$(git -C "$repo" rev-parse "${1:-HEAD}")
n=${2:-20}
parallel=${3:-1}
out=${OUT:-/tmp/fresh-runs}
parent=$(dirname "$repo")
mkdir -p "$out"
python3 -m venv "$out/venv"
. "$out/venv/bin/activate"
pip install -q --upgrade pip >/dev/null 2>&1
echo "commit $commit, $n runs, $parallel at a time, start $(date -u +%FT%T)" > "$out/summary.txt"

one() {  # run $1: a fresh clone, the command, one summary line, the clone removed
  local i=$1 d="$parent/fresh-run-$1" t0 rc
  rm -rf "$d" && git clone -q "$repo" "$d" && git -C "$d" checkout -q "$commit" || return 1
  t0=$(date +%s)
  if [ "$i" = 1 ]; then
    (cd "$d" && timeout 3600 bash -c 'pip install --no-binary gdist ".[test]" "./plugins/napari-geodesia[testing]" && pytest') > "$out/run$i.log" 2>&1
  else
    (cd "$d" && timeout 3600 pytest) > "$out/run$i.log" 2>&1
  fi
  rc=$?
  echo "run $i rc=$rc $(( $(date +%s) - t0 ))s $(grep -E '(passed|failed|error)' "$out/run$i.log" | tail -1)" >> "$out/summary.txt"
  rm -rf "$d"
}

one 1 || exit 1  # the install
i=2
while [ "$i" -le "$n" ]; do
  for k in $(seq 0 $((parallel - 1))); do
    [ $((i + k)) -le "$n" ] && one $((i + k)) &
  done
  wait
  i=$((i + parallel))
done
echo "end $(date -u +%FT%T); red runs: $(grep -vc 'rc=0' <(tail -n +2 "$out/summary.txt"))" >> "$out/summary.txt"
cat "$out/summary.txt"
