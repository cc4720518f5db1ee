#!/usr/bin/env bash
# A bounded, reproducible pass of every fuzz target of a -DLANCER_FUZZ=ON build:
#   tests/fuzz/run_fuzzers.sh BUILD_DIR [SECONDS]     (`make fuzz`; SECONDS defaults to 20)
# Each target starts from its seeds and regression inputs (which it replays first) with
# libFuzzer's seed 1 and a fresh working corpus, and runs for SECONDS. Its log, corpus and
# any crash-/timeout-/leak- input are in BUILD_DIR/fuzz/NAME/. Exits 1 if any target
# failed, after running them all; prints the executions of each.
set -uo pipefail
build=${1:?usage: run_fuzzers.sh BUILD_DIR [SECONDS]}
seconds=${2:-20}
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
failed=()
printf '%-16s %10s %8s %s\n' target executions seconds result
for binary in "$build"/bin/fuzz_*; do
  name=${binary##*/fuzz_}
  dir=$build/fuzz/$name
  rm -rf "$dir/corpus" "$dir/artifacts" && mkdir -p "$dir/corpus" "$dir/artifacts"
  corpora=("$dir/corpus" "$dir/seeds")
  [ -d "$source_dir/tests/fuzz/regressions/$name" ] && corpora+=("$source_dir/tests/fuzz/regressions/$name")
  read -r -a options < "$dir/options"
  start=$SECONDS
  # -timeout: one input running 10 s is a hang; -rss_limit_mb (and the malloc limit it
  # implies) bounds what one input may take, well under the machine's memory.
  "$binary" -seed=1 -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$dir/artifacts/" "${options[@]}" "${corpora[@]}" \
    > "$dir/log" 2>&1
  status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)
  if [ "$status" = 0 ]; then
    result=ok
  else
    result="FAILED (exit $status): $(ls "$dir/artifacts")"
    failed+=("$name")
  fi
  printf '%-16s %10s %8s %s\n' "$name" "${runs:-?}" $((SECONDS - start)) "$result"
done
for name in "${failed[@]}"; do
  echo "--- fuzz_$name: the end of $build/fuzz/$name/log"
  grep -v '^#[0-9]' "$build/fuzz/$name/log" | tail -40
done
[ ${#failed[@]} = 0 ]
