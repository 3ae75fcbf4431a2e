#!/usr/bin/env bash
# scripts/bench-gaits end to end at a toy budget, both algorithms side by side (--parallel 2) with
# --robust: the table has a number for every (algorithm, budget), the robust runs' stored
# setups hold the standard suite's ranges and K (the path the README's robust-fitness table is
# measured on), and a second table checks the best, mean and picked genomes in the suite.
#   bench_gaits_smoke.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1" build="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "bench_gaits_smoke: $*" >&2; cat "$tmp/table" >&2 || true; exit 1; }

SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/runs" --seeds 1 --workers 1 --parallel 2 \
  --setups a1-sine-n2 --episode-seconds 1.2 --robust 2 --cma-sigma0 0.01 --cma-lambda 6 --validate 2 --progress-seconds 1 \
  50 100 >"$tmp/table" 2>"$tmp/bench.err" || { cat "$tmp/bench.err" >&2; fail "bench-gaits failed"; }
# Progress while the runs evolve: their evaluations out of the budget and their best so far.
grep -Eq "^bench-gaits: [0-9]{2}:[0-9]{2} a1-sine-n2 (GA|CMA_ES) seed 1: [0-9]+/100 evaluations, generation [0-9]+, best " \
  "$tmp/bench.err" || { cat "$tmp/bench.err" >&2; fail "no progress line while the runs evolved"; }

for row in "GA/robust2 50" "GA/robust2 100" "CMA_ES/0.01/lambda6/robust2 50" "CMA_ES/0.01/lambda6/robust2 100"; do
  algo="${row% *}" budget="${row#* }"
  median=$(awk -v a="$algo" -v b="$budget" '$1 == "a1-sine-n2" && $2 == a && $3 == b {print $4}' "$tmp/table")
  [ -n "$median" ] || fail "no row for $algo at $budget evaluations"
  [[ "$median" =~ ^-?[0-9]+\.[0-9]+$ ]] || fail "$algo at $budget: median '$median' is not a number"
done
# Every budget's row has the same 7 fields; the genomes' checks are a table of their own.
fields=$(awk '$1 == "a1-sine-n2" && $3 ~ /^[0-9]+$/ && $4 ~ /^-?[0-9]+\./ {print NF}' "$tmp/table" | sort -u)
[ "$fields" = 7 ] || fail "budget rows have '$fields' fields, expected 7"
# The second table: best claims the run's best and the picked genome its validation median, each
# with a suite median, its share of the claim and a no-abort percentage, the picked one also its
# holdout median; the CMA-ES mean claims nothing; the GA has no mean.
check_row() {  # ALGORITHM GENOME: prints claimed holdout suite_q50 kept no_abort
  awk -v a="$1" -v g="$2" '$1 == "a1-sine-n2" && $2 == a && $3 == g {print $4, $5, $6, $7, $8}' "$tmp/table"
}
number='-?[0-9]+\.[0-9]+'
for algo in "GA/robust2" "CMA_ES/0.01/lambda6/robust2"; do
  row=$(check_row "$algo" best)
  [[ "$row" =~ ^$number\ -\ $number\ $number\ [0-9]+%$ ]] || fail "$algo: no check of its best genome: '$row'"
  row=$(check_row "$algo" picked)
  [[ "$row" =~ ^$number\ $number\ $number\ $number\ [0-9]+%$ ]] || fail "$algo: no check of its picked genome: '$row'"
  best_claim=$(check_row "$algo" best | cut -d' ' -f1)
  table_best=$(awk -v a="$algo" '$1 == "a1-sine-n2" && $2 == a && $3 == 100 {print $4}' "$tmp/table")
  [ "$best_claim" = "$table_best" ] || fail "$algo: best claims $best_claim, the 100-evaluation row says $table_best"
done
mean_row=$(check_row "CMA_ES/0.01/lambda6/robust2" mean)
[[ "$mean_row" =~ ^-\ -\ $number\ -\ [0-9]+%$ ]] || fail "no check of the CMA-ES mean: '$mean_row'"
[ -z "$(check_row "GA/robust2" mean)" ] || fail "the GA has a mean row"
# The picked genome names its source and what it scored in the validation worlds.
for algo in GA CMA_ES; do
  picked="$tmp/runs/a1-sine-n2-$algo-1.db.picked.genome"
  grep -q "^# Picked by scripts/pick-gait from run 'bench'" "$picked" || fail "$algo: $picked has no pick-gait header"
  "$build/bin/evo-worker" eval --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --set task.episode_seconds=1.2 \
    --genome "$picked" >/dev/null || fail "$algo: evo-worker eval refuses the picked genome"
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
# --cma-lambda reaches the CMA-ES run (6 a generation, not the default 15 of 51 genes).
grep -q "^    lambda: 6$" "$tmp/export-CMA_ES/setup.pbtxt" || fail "the CMA-ES run's stored setup has no lambda 6"
gen1=$("$build/bin/evo-ctl" --db "$tmp/runs/a1-sine-n2-CMA_ES-1.db" history bench --csv | awk -F, 'NR == 2 {print $6}')
[ "$gen1" = 6 ] || fail "the CMA-ES run's first generation evaluated '$gen1' genomes, expected 6"
# A robust run's best is the luckiest draw over worlds: evo-ctl best says so and points to
# pick-gait, on stderr and in the genome file's header.
"$build/bin/evo-ctl" --db "$tmp/runs/a1-sine-n2-GA-1.db" best bench --out "$tmp/best.genome" \
  >/dev/null 2>"$tmp/best.err" || fail "evo-ctl best failed: $(cat "$tmp/best.err")"
grep -q "so its best is the luckiest draw over them.*scripts/pick-gait" "$tmp/best.err" ||
  fail "evo-ctl best on a robust run gave no luckiest-draw note: '$(cat "$tmp/best.err")'"
head -1 "$tmp/best.genome" | grep -q "so the luckiest draw$" || fail "the best genome's header does not say it is the luckiest draw"
# pick-gait itself: it keeps the candidate with the highest median, writes that candidate's genes
# bit for bit, its claim replays in the validation worlds, and with a budget it picks from the
# generations within it.
cma_db="$tmp/runs/a1-sine-n2-CMA_ES-1.db"
SIMLOID_BUILD_DIR="$build" "$src/scripts/pick-gait" --db "$cma_db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --set task.episode_seconds=1.2 --generations 3 --every 2 \
  --worlds 3 --holdout 2 --up-to-evaluations 84 --out "$tmp/pick.genome" >"$tmp/pick.out" 2>"$tmp/pick.err" ||
  fail "pick-gait failed: $(cat "$tmp/pick.err")"
read -r _ kind generation claim _ episodes holdout _ < <(tail -1 "$tmp/pick.out")
candidates=$(awk '$1 == "mean" || $1 == "best"' "$tmp/pick.out")
[ "$(echo "$candidates" | wc -l)" = 6 ] || fail "pick-gait: expected 6 candidates (3 generations, mean and best): $candidates"
[ "$episodes" = 20 ] || fail "pick-gait: validation cost $episodes episodes, expected 6 x 3 and 2 holdout"
highest=$(echo "$candidates" | awk '{ print $3 }' | sort -g | tail -1)
[ "$(printf %.3f "$claim")" = "$highest" ] || fail "pick-gait kept $claim, the highest median is $highest"
within=$(awk -F, 'NR > 1 { e += $6; if (e <= 84) g = $1 } END { print g }' "$cma_db.csv")
first=$(echo "$candidates" | awk '{ print $2 }' | sort -n | tail -1)
[ "$first" = "$within" ] || fail "pick-gait started at generation $first, the newest within 84 evaluations is $within"
# --budget charges the pick's own episodes: 6 candidates x 3 worlds and 2 holdout worlds at K = 2
# are 10 evaluations, so a budget of 94 picks from the generations within 84, the same pick as above.
SIMLOID_BUILD_DIR="$build" "$src/scripts/pick-gait" --db "$cma_db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --set task.episode_seconds=1.2 --generations 3 --every 2 \
  --worlds 3 --holdout 2 --budget 94 --out "$tmp/pick-budget.genome" >"$tmp/pick-budget.out" 2>"$tmp/pick-budget.err" ||
  fail "pick-gait --budget failed: $(cat "$tmp/pick-budget.err")"
grep -q "may cost 10 (6 candidates x 3 episodes and 2 holdout episodes, 2 per evaluation), so it picks from the generations within 84" \
  "$tmp/pick-budget.err" || fail "pick-gait --budget 94: '$(cat "$tmp/pick-budget.err")'"
cmp -s "$tmp/pick.out" "$tmp/pick-budget.out" || fail "pick-gait --budget 94 did not pick as --up-to-evaluations 84"
mean_flag=()
[ "$kind" = mean ] && mean_flag=(--mean)
"$build/bin/evo-ctl" --db "$cma_db" best bench "${mean_flag[@]}" --generation "$generation" \
  --out "$tmp/candidate.genome" >/dev/null 2>&1
cmp -s <(grep -v '^#' "$tmp/pick.genome") <(grep -v '^#' "$tmp/candidate.genome") ||
  fail "the picked genome's genes are not $kind of generation $generation's"
replayed=$("$build/bin/evo-worker" robustness --setup "$src/deploy/setups/a1-sine-n2.pbtxt" \
  --set task.episode_seconds=1.2 --set seed=4242 --genome "$tmp/pick.genome" \
  --suite "$src/deploy/suites/standard.pbtxt" --trials 3 --json |
  python3 -c 'import json, sys; print("%.17g" % json.load(sys.stdin)["q50"])')
[ "$replayed" = "$claim" ] || fail "the pick claims $claim, its validation worlds replay $replayed"
# Its holdout figure is the winner in worlds of seed 4243, which no candidate played.
replayed=$("$build/bin/evo-worker" robustness --setup "$src/deploy/setups/a1-sine-n2.pbtxt" \
  --set task.episode_seconds=1.2 --set seed=4243 --genome "$tmp/pick.genome" \
  --suite "$src/deploy/suites/standard.pbtxt" --trials 2 --json |
  python3 -c 'import json, sys; print("%.17g" % json.load(sys.stdin)["q50"])')
[ "$replayed" = "$holdout" ] || fail "the pick's holdout says $holdout, its holdout worlds replay $replayed"
if ! grep -q "^# That median is the highest of them; in 2 holdout worlds (seed 4243), which took no part$" \
    "$tmp/pick.genome" || ! grep -q "^# in the choice: median $(printf %.3f "$holdout") m" "$tmp/pick.genome"; then
  fail "the picked genome's header has no holdout figure"
fi
# --kinds mean: the CMA-ES means alone, charged as such (3 candidates x 3 worlds and 2 holdout
# episodes are 6 evaluations of 2), and the same mean wins as among means and bests when a mean won.
SIMLOID_BUILD_DIR="$build" "$src/scripts/pick-gait" --db "$cma_db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --set task.episode_seconds=1.2 --generations 3 --every 2 \
  --worlds 3 --holdout 2 --budget 90 --kinds mean --out "$tmp/pick-means.genome" >"$tmp/pick-means.out" \
  2>"$tmp/pick-means.err" || fail "pick-gait --kinds mean failed: $(cat "$tmp/pick-means.err")"
grep -q "may cost 6 (3 candidates x 3 episodes and 2 holdout episodes, 2 per evaluation), so it picks from the generations within 84" \
  "$tmp/pick-means.err" || fail "pick-gait --kinds mean --budget 90: '$(cat "$tmp/pick-means.err")'"
mean_candidates=$(awk '$1 == "mean" || $1 == "best"' "$tmp/pick-means.out")
if [ "$(echo "$mean_candidates" | awk '$1 == "mean"' | wc -l)" != 3 ] || [ "$(echo "$mean_candidates" | wc -l)" != 3 ]; then
  fail "pick-gait --kinds mean: expected 3 mean candidates: $mean_candidates"
fi
cmp -s <(echo "$mean_candidates" | sort) <(echo "$candidates" | awk '$1 == "mean"' | sort) ||
  fail "pick-gait --kinds mean: the means scored otherwise than among all candidates"
[ "$kind" != mean ] || cmp -s <(grep -v '^#' "$tmp/pick-means.genome") <(grep -v '^#' "$tmp/pick.genome") ||
  fail "pick-gait --kinds mean picked another mean than the pick among all candidates"
# pick-gait on bad input: exit 2, naming what is wrong, and no genome written.
db="$tmp/runs/a1-sine-n2-CMA_ES-1.db"
said() {  # EXPECTED ARGS...: pick-gait must exit 2 with EXPECTED on stderr
  local expected="$1" rc=0; shift
  SIMLOID_BUILD_DIR="$build" "$src/scripts/pick-gait" "$@" --out "$tmp/never.genome" >/dev/null 2>"$tmp/err" || rc=$?
  [ "$rc" = 2 ] || fail "pick-gait $*: exit $rc, expected 2"
  grep -qF -- "$expected" "$tmp/err" || fail "pick-gait $*: said '$(cat "$tmp/err")', expected '$expected'"
  [ ! -e "$tmp/never.genome" ] || fail "pick-gait $*: wrote a genome"
}
said "holds no run 'nosuch'" --db "$db" --run nosuch --setup "$src/deploy/setups/a1-sine-n2.pbtxt"
said "no completed generation within 5 evaluations" --db "$db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --up-to-evaluations 5
head -c 4096 /dev/urandom >"$tmp/damaged.db"
said "not a SQLite database" --db "$tmp/damaged.db" --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt"
grep -q Traceback "$tmp/err" && fail "pick-gait on a damaged file: a Python traceback instead of evo-ctl's message"
said "--db $tmp/none.db: no such file" --db "$tmp/none.db" --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt"
said "--seed 1 is the setup's own seed" --db "$db" --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --seed 1
said "--seed 7 is the setup's own seed" --db "$db" --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt" \
  --set seed=7 --seed 7
said "--budget 9: the validation alone may cost 45 evaluations (16 candidates x 5 episodes and 10 holdout episodes, 2 per evaluation)" \
  --db "$db" --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --worlds 5 --budget 9
said "--kinds 'worst': 'worst' is not mean or best" --db "$db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --kinds worst
said "--kinds mean: run 'bench' is GA, which has no distribution mean" --db "$tmp/runs/a1-sine-n2-GA-1.db" \
  --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --kinds mean
said "--up-to-evaluations and --budget both set a limit" --db "$db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --budget 100 --up-to-evaluations 50
# An evo-ctl older than the script (no episodes_per_evaluation in its status) is refused, not
# taken as K = 1, which would charge a robust run's validation twice.
mkdir -p "$tmp/old/bin"
ln -s "$build/bin/evo-worker" "$tmp/old/bin/evo-worker"
cat >"$tmp/old/bin/evo-ctl" <<OLD
#!/usr/bin/env bash
"$build/bin/evo-ctl" "\$@" | python3 -c 'import json, sys
d = json.load(sys.stdin)
for r in d["runs"]: r.pop("episodes_per_evaluation")
print(json.dumps(d))'
OLD
chmod +x "$tmp/old/bin/evo-ctl"
rc=0
SIMLOID_BUILD_DIR="$tmp/old" "$src/scripts/pick-gait" --db "$db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --budget 100 --out "$tmp/never.genome" >/dev/null 2>"$tmp/err" || rc=$?
if [ "$rc" != 2 ] || ! grep -q "is older than this script" "$tmp/err" || [ -e "$tmp/never.genome" ]; then
  fail "pick-gait with an old evo-ctl: exit $rc, '$(cat "$tmp/err")'"
fi
# One older still, from before `evo-ctl status RUN`: CLI11 refuses the run's name.
cat >"$tmp/old/bin/evo-ctl" <<'OLD'
#!/usr/bin/env bash
for a in "$@"; do [ "$a" = bench ] && { echo "The following argument was not expected: bench" >&2; exit 109; }; done
OLD
rc=0
SIMLOID_BUILD_DIR="$tmp/old" "$src/scripts/pick-gait" --db "$db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --out "$tmp/never.genome" >/dev/null 2>"$tmp/err" || rc=$?
if [ "$rc" != 2 ] || ! grep -q "is older than this script (its status takes no RUN): rebuild it" "$tmp/err"; then
  fail "pick-gait with an evo-ctl without status RUN: exit $rc, '$(cat "$tmp/err")'"
fi
rc=0
SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/never" --cma-lambda 1 50 >/dev/null 2>"$tmp/err" || rc=$?
if [ "$rc" != 2 ] || ! grep -q "cma-lambda '1': expected a whole number of at least 2" "$tmp/err"; then
  fail "bench-gaits --cma-lambda 1: exit $rc, '$(cat "$tmp/err")'"
fi
[ ! -e "$tmp/never" ] || fail "bench-gaits --cma-lambda 1 made its --out folder"
said "--holdout 'x' is not a whole number" --db "$db" --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --holdout x
said "--seed 0: its holdout worlds (seed 1) are the setup's own" --db "$db" --run bench \
  --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --seed 0
said "'0' is not a positive whole number" --db "$db" --run bench --setup "$src/deploy/setups/a1-sine-n2.pbtxt" --worlds 0
# --evolve-set shapes the evolution's fitness alone: the run stores the override, its row is
# labelled with it, and the checks play the setup file without it. An energy penalty changes
# every episode's fitness (a deviation penalty does not change an episode that aborts during the
# init phase, which scores 0), so a check that kept it would not replay without it.
SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/shaped" --seeds 1 --workers 1 \
  --setups a1-sine-n2 --algorithms CMA_ES --episode-seconds 1.2 --robust 2 --cma-sigma0 0.01 --cma-lambda 6 \
  --validate 2 --trials 2 --progress-seconds 0 --evolve-set task.energy_penalty_per_j=0.5 --pick-kinds mean 60 \
  >"$tmp/shaped.table" 2>"$tmp/shaped.err" || { cat "$tmp/shaped.err" >&2; fail "bench-gaits --evolve-set failed"; }
shaped_label="CMA_ES/0.01/lambda6/robust2/energy_penalty_per_j=0.5"
awk -v a="$shaped_label" '$1 == "a1-sine-n2" && $2 == a && $3 == 60 { found = 1 } END { exit !found }' \
  "$tmp/shaped.table" || { cat "$tmp/shaped.table" >&2; fail "no row labelled $shaped_label"; }
grep -q "^(evolved with task.energy_penalty_per_j=0.5: " "$tmp/shaped.table" || fail "the table does not say what the runs evolved with"
shaped_db="$tmp/shaped/a1-sine-n2-CMA_ES-1.db"
"$build/bin/evo-ctl" --db "$shaped_db" export-setup bench --out "$tmp/export-shaped" >/dev/null
grep -q "^  energy_penalty_per_j: 0.5$" "$tmp/export-shaped/setup.pbtxt" || fail "the shaped run's stored setup has no penalty"
# --pick-kinds mean: one candidate per generation, a mean (a mixed pick plays two).
read -r picked_among generations_played < <(python3 -c '
import re, sys
h = open(sys.argv[1]).read()
n = re.search(r"highest median of (\d+) candidates", h).group(1)
a, b, k = re.search(r"\(generations (\d+) down to (\d+), every (\d+)\)", h).groups()
print(n, (int(a) - int(b)) // int(k) + 1)' "$shaped_db.picked.genome")
if [ "$picked_among" != "$generations_played" ] || ! grep -q "^# the CMA-ES mean that generation" "$shaped_db.picked.genome"; then
  fail "--pick-kinds mean: the pick played $picked_among candidates of $generations_played generations"
fi
grep -q "^(CMA-ES picked among its means alone: --pick-kinds)$" "$tmp/shaped.table" || fail "the table does not say the pick played means alone"
shaped_q50=$(awk '$3 == "picked" { print $7 }' "$shaped_db.checks")
[ -n "$shaped_q50" ] || fail "the shaped run has no check of its picked genome: '$(cat "$shaped_db.checks")'"
suite_q50() {  # SET...: the picked genome's suite median with these overrides
  "$build/bin/evo-worker" robustness --setup "$src/deploy/setups/a1-sine-n2.pbtxt" "$@" \
    --set task.episode_seconds=1.2 --genome "$shaped_db.picked.genome" \
    --suite "$src/deploy/suites/standard.pbtxt" --trials 2 --json | python3 -c 'import json, sys; print(json.load(sys.stdin)["q50"])'
}
[ "$(suite_q50)" = "$shaped_q50" ] || fail "the shaped pick's suite check says $shaped_q50, the setup file replays $(suite_q50)"
[ "$(suite_q50 --set task.energy_penalty_per_j=0.5)" != "$shaped_q50" ] ||
  fail "the penalty does not change the pick's suite median, so the check above proves nothing"
rc=0
SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/never" --setups a1-sine-n2 \
  --evolve-set task.nosuch=1 50 >/dev/null 2>"$tmp/err" || rc=$?
if [ "$rc" != 2 ] || ! grep -q "evolve-set 'task.nosuch=1' on a1-sine-n2: .*task.nosuch: unknown field" "$tmp/err"; then
  fail "bench-gaits --evolve-set task.nosuch=1: exit $rc, '$(cat "$tmp/err")'"
fi
[ ! -e "$tmp/never" ] || fail "bench-gaits with a bad --evolve-set made its --out folder"
rc=0
SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/never" --pick-kinds worst 50 >/dev/null 2>"$tmp/err" || rc=$?
if [ "$rc" != 2 ] || ! grep -q "pick-kinds 'worst': 'worst' is not mean or best" "$tmp/err" || [ -e "$tmp/never" ]; then
  fail "bench-gaits --pick-kinds worst: exit $rc, '$(cat "$tmp/err")'"
fi
# The same command again keeps the finished runs: the same table, and one run per database.
SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/runs" --seeds 1 --workers 1 --parallel 2 \
  --setups a1-sine-n2 --episode-seconds 1.2 --robust 2 --cma-sigma0 0.01 --cma-lambda 6 --validate 2 50 100 >"$tmp/again"
cmp -s "$tmp/table" "$tmp/again" || { diff "$tmp/table" "$tmp/again" >&2; fail "a second invocation changed the table"; }
for algo in GA CMA_ES; do
  runs=$("$build/bin/evo-ctl" --db "$tmp/runs/a1-sine-n2-$algo-1.db" status | grep -c ' bench ')
  [ "$runs" = 1 ] || fail "$algo: a second invocation left $runs runs in the database, expected 1"
done
# --pick-kinds reaches CMA-ES picks alone, so a GA-only table must not say it picked among means.
SIMLOID_BUILD_DIR="$build" "$src/scripts/bench-gaits" --out "$tmp/runs" --seeds 1 --workers 1 --parallel 2 \
  --setups a1-sine-n2 --algorithms GA --episode-seconds 1.2 --robust 2 --validate 2 --pick-kinds mean 50 100 \
  >"$tmp/ga-only" 2>"$tmp/ga-only.err" || { cat "$tmp/ga-only.err" >&2; fail "bench-gaits --algorithms GA --pick-kinds mean failed"; }
grep -q "^a1-sine-n2 " "$tmp/ga-only" || { cat "$tmp/ga-only" >&2; fail "the GA-only table has no a1-sine-n2 row"; }
! grep -q "means alone" "$tmp/ga-only" || fail "a GA-only table says CMA-ES picked among its means alone"
echo "bench_gaits_smoke: ok"
