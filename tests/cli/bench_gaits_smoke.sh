#!/usr/bin/env bash
# scripts/bench-gaits end to end at a toy budget, both algorithms side by side (--parallel 2) with
# --robust: the table has a number for every (algorithm, budget) and the robust runs' stored
# setups hold the standard suite's ranges and K (the path the README's robust-fitness table is
# measured on), and the largest budget's rows add the best genome's robustness check.
#   bench_gaits_smoke.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1" build="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "bench_gaits_smoke: $*" >&2; cat "$tmp/table" >&2 || true; exit 1; }

SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/runs" --seeds 1 --workers 1 --parallel 2 \
  --setups a1-sine-n2 --episode-seconds 1.2 --robust 2 --cma-sigma0 0.01 50 100 >"$tmp/table"

for row in "GA/robust2 50" "GA/robust2 100" "CMA_ES/0.01/robust2 50" "CMA_ES/0.01/robust2 100"; do
  algo="${row% *}" budget="${row#* }"
  median=$(awk -v a="$algo" -v b="$budget" '$1 == "a1-sine-n2" && $2 == a && $3 == b {print $4}' "$tmp/table")
  [ -n "$median" ] || fail "no row for $algo at $budget evaluations"
  [[ "$median" =~ ^-?[0-9]+\.[0-9]+$ ]] || fail "$algo at $budget: median '$median' is not a number"
done
# The largest budget's rows carry the best genome's check in the suite's worlds: a median
# distance, its share of the best fitness and a no-abort percentage.
for algo in "GA/robust2" "CMA_ES/0.01/robust2"; do
  check=$(awk -v a="$algo" '$1 == "a1-sine-n2" && $2 == a && $3 == 100 {print $8, $9, $10}' "$tmp/table")
  [[ "$check" =~ ^-?[0-9]+\.[0-9]+\ -?[0-9]+\.[0-9]+\ [0-9]+%$ ]] || fail "$algo: no suite check at 100 evaluations: '$check'"
  fields=$(awk -v a="$algo" '$1 == "a1-sine-n2" && $2 == a && $3 == 100 {print NF}' "$tmp/table")
  # CMA-ES adds its last distribution mean's median and no-abort rate; the GA has no mean.
  case "$algo" in
    CMA*) [ "$fields" = 12 ] || fail "$algo: $fields fields at 100 evaluations, expected 12 (with the mean's check)"
          mean_check=$(awk -v a="$algo" '$1 == "a1-sine-n2" && $2 == a && $3 == 100 {print $11, $12}' "$tmp/table")
          [[ "$mean_check" =~ ^-?[0-9]+\.[0-9]+\ [0-9]+%$ ]] || fail "$algo: no check of the mean: '$mean_check'" ;;
    *) [ "$fields" = 10 ] || fail "$algo: $fields fields at 100 evaluations, expected 10" ;;
  esac
  other=$(awk -v a="$algo" '$1 == "a1-sine-n2" && $2 == a && $3 == 50 {print NF}' "$tmp/table")
  [ "$other" = 7 ] || fail "$algo: the 50-evaluation row has $other fields, expected 7 (no check below the largest budget)"
done
for algo in GA CMA_ES; do
  [ -s "$tmp/runs/a1-sine-n2-$algo-1.db.robustness.json" ] || fail "$algo: no robustness JSON for the best genome"
  [ "$algo" = GA ] || [ -s "$tmp/runs/a1-sine-n2-$algo-1.db.mean.genome" ] || fail "$algo: no mean genome"
  db="$tmp/runs/a1-sine-n2-$algo-1.db"
  [ -f "$db" ] || fail "$db missing"
  "$build/bin/evo-ctl" --db "$db" export-setup bench --out "$tmp/export-$algo" >/dev/null
  setup="$tmp/export-$algo/setup.pbtxt"
  awk '/^randomization \{/ { r = 1 } r && /supply_voltage_v \{/ { found = 1 } END { exit !found }' \
    "$setup" || fail "$algo: stored setup has no randomization section with the suite's ranges"
  grep -q "^  episodes: 2$" "$setup" || fail "$algo: stored setup does not evaluate over 2 worlds"
  grep -q "randomize_episodes: true" "$setup" || fail "$algo: stored setup keeps the same worlds"
  if grep -q "randomization_suite" "$setup"; then fail "$algo: stored setup still names the suite file"; fi
done
# The same command again keeps the finished runs: the same table, and one run per database.
SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/runs" --seeds 1 --workers 1 --parallel 2 \
  --setups a1-sine-n2 --episode-seconds 1.2 --robust 2 --cma-sigma0 0.01 50 100 >"$tmp/again"
cmp -s "$tmp/table" "$tmp/again" || { diff "$tmp/table" "$tmp/again" >&2; fail "a second invocation changed the table"; }
for algo in GA CMA_ES; do
  runs=$("$build/bin/evo-ctl" --db "$tmp/runs/a1-sine-n2-$algo-1.db" status | grep -c ' bench ')
  [ "$runs" = 1 ] || fail "$algo: a second invocation left $runs runs in the database, expected 1"
done
echo "bench_gaits_smoke: ok"
