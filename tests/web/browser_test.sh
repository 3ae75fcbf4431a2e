#!/usr/bin/env bash
# The web view in a real browser (headless Chromium, Debian's `chromium`, installed by
# scripts/bootstrap or here when missing): a real evolution on 127.0.0.1 with evo-master --http
# watched live, then evo-ctl serve on the finished file: the runs page's DOM (one row per run),
# the run page's plot (one point per generation), an individual's replay at two scrub positions
# (screenshots that differ and are not blank), a static report opened from file://, bad input
# (unknown run and individual, a damaged file, writes), and no request to any host but 127.0.0.1.
#
# usage: browser_test.sh BIN_DIR WORK_DIR SOURCE_DIR
# SIMLOID_SHOTS_DIR=DIR also copies the run page and replay screenshots there (scripts/screenshots);
# SIMLOID_BROWSER_SETUP / SIMLOID_BROWSER_SETS pick the evolution (default: a 4-generation demo).
set -euo pipefail
bin="$1" work="$2" src="$3"
rm -rf "$work" && mkdir -p "$work"
cd "$work"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
step() { echo "== $*"; }

if ! command -v chromium >/dev/null; then
  step "installing chromium"
  bash "$src/scripts/bootstrap" >/dev/null
fi

# Every page load goes through here: no host resolves but 127.0.0.1, and the net log is kept
# so check_netlog.py can prove nothing else was asked for.
chrome() {
  # A folder per load (profile + net log): loads run in $(...) subshells, so no counter.
  local d
  d=$(mktemp -d "$work/load.XXXX")
  timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --disable-default-apps --disable-extensions --bwsi --disable-features=NetworkTimeServiceQuerying \
    --enable-unsafe-swiftshader --hide-scrollbars \
    --user-data-dir="$d/profile" --host-resolver-rules="MAP * ~NOTFOUND, EXCLUDE 127.0.0.1" \
    --log-net-log="$d/net.json" "$@" 2>>"$d/chromium.log"
  python3 "$src/tests/web/check_netlog.py" "$d/net.json" >"$d/netlog.txt" ||
    fail "page load $d ($*) left 127.0.0.1: $(cat "$d/netlog.txt")"
  rm -rf "$d/profile"
}
dom() { chrome --virtual-time-budget="${2:-3000}" --dump-dom "$1"; }
shot() { chrome --virtual-time-budget="${4:-6000}" --window-size="${3:-1280,1000}" --screenshot="$2" "$1" >/dev/null; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
wait_for() {  # URL [tries]: until it answers 200; a 500 (a replay that failed) is final
  for _ in $(seq "${2:-300}"); do
    status=$(curl -s -o "$work/wait_for.txt" -w '%{http_code}' "$1" || true)
    [ "$status" = 200 ] && return 0
    [ "$status" = 500 ] && fail "$1 answered 500: $(head -c 400 "$work/wait_for.txt")"
    sleep 0.2
  done
  fail "no answer from $1"
}
code() { curl -s -o "$work/body.txt" -w '%{http_code}' "$@"; }

setup="${SIMLOID_BROWSER_SETUP:-$src/deploy/setups/demo.pbtxt}"
read -r -a sets <<<"${SIMLOID_BROWSER_SETS:---set evolution.cma_es.lambda=6 --set evolution.max_generations=4 --set task.episode_seconds=2}"
generations=$(grep -o 'max_generations=[0-9]*' <<<"${sets[*]}" | cut -d= -f2 || true)
generations="${generations:-$(sed -n 's/.*max_generations: *\([0-9]*\).*/\1/p' "$setup")}"

step "evolution with evo-master --http (live view)"
port=$(free_port)
"$bin/evo-master" --db runs.db --setup "$setup" "${sets[@]}" --bind tcp://127.0.0.1:0 \
  --local-workers 2 --http "127.0.0.1:$port" >master.out 2>master.log &
pids+=($!)
master=$!
wait_for "http://127.0.0.1:$port/"
live=$(dom "http://127.0.0.1:$port/")
grep -q 'class="run" data-run="1"' <<<"$live" || fail "live runs page lacks run 1"
grep -q 'Live view' <<<"$live" || fail "live page does not say it is live"
[ "$(curl -s -o /dev/null -w '%{http_code}' -d state=stopped "http://127.0.0.1:$port/runs/1")" = 405 ] ||
  fail "the live view accepted a POST"
# The master keeps serving after the run ends; stopped by SIGTERM once the file says finished.
for _ in $(seq 1500); do
  grep -q '"state": *"finished"' <("$bin/evo-ctl" --db runs.db status --json 2>/dev/null) && break
  sleep 0.2
done
done_page=$(dom "http://127.0.0.1:$port/runs/1")
grep -q 'state-finished' <<<"$done_page" || fail "the live run page does not show the run finished"
kill -TERM "$master"
wait "$master" || fail "evo-master failed: $(tail -5 master.log)"
pids=()
[ -f runs.db ] || fail "no database"

step "evo-ctl serve"
"$bin/evo-ctl" --db runs.db serve --http 127.0.0.1:0 --url-file url.txt \
  --replay-cache "$work/replays" >serve.out 2>serve.log &
pids+=($!)
for _ in $(seq 100); do [ -s url.txt ] && break; sleep 0.1; done
url=$(cat url.txt)
[[ "$url" == http://127.0.0.1:* ]] || fail "serve did not bind 127.0.0.1: $url"

runs=$(dom "$url/")
[ "$(grep -o '<tr class="run"' <<<"$runs" | wc -l)" = 1 ] || fail "runs page: expected one row"
grep -q 'state-finished' <<<"$runs" || fail "runs page: run not finished"

run=$(dom "$url/runs/1")
points=$(grep -o 'data-series="best" data-points="[0-9]*"' <<<"$run" | sed 's/.*="//;s/"$//')
[ "$points" = "$generations" ] || fail "run page: best curve has ${points:-no} points for $generations generations"
grep -q 'data-generations="'"$generations"'" data-bucket="1"' <<<"$run" || fail "run page: thinning not stated"
grep -q 'id="setup"' <<<"$run" || fail "run page: no setup text"
logx=$(dom "$url/runs/1?logx=1")
grep -q 'generation (log scale)' <<<"$logx" || fail "log-x plot missing"
shot "$url/runs/1" run-page.png 1280,1300 3000

step "individual replay"
best=$(grep -o 'id="best-link" href="[^"]*"' <<<"$run" | sed 's/.*href="//;s/"$//')
[ -n "$best" ] || fail "run page: no best individual link"
api="$url/api/replay/${best#/runs/}"
api="${api/\/generations\//\/}"
api="${api/\/individuals\//\/}"
# The first request queues evo-worker; the page polls, so does this script before the shots.
wait_for "$api" 600
curl -s "$api" -o replay.json
python3 - replay.json <<'PY' || fail "replay document"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "simloid-replay" and d["frames"] > 50, d.get("frames")
PY
page=$(dom "$url$best?t=1" 8000)
grep -q 'data-ready="1"' <<<"$page" || fail "replay page did not start the player: $(grep -o 'id="replay-status"[^<]*' <<<"$page")"
grep -q 'reproduces it bit for bit' <<<"$page" || fail "replayed fitness differs from the stored one"
# The gait figures beside the replay: whether the individual steps, and its touchdowns.
grep -Eq '<th>walking</th><td class="mono">(steps|does not step[^<]*)</td>' <<<"$page" ||
  fail "replay page: no walking verdict from the gait figures"
grep -q '<th>touchdowns</th>' <<<"$page" || fail "replay page: no touchdowns row"
[ "$(grep -o 'class="plot"' <<<"$page" | wc -l)" -ge 20 ] || fail "joint plots missing"
shot "$url$best?t=0.5" replay-a.png 1280,1000
shot "$url$best?t=2.5" replay-b.png 1280,1000
for f in replay-a.png replay-b.png run-page.png; do
  colors=$(python3 "$src/tests/web/png_check.py" info "$f" | sed 's/.*colors=//')
  [ "$colors" -gt 50 ] || fail "$f looks blank ($colors colours)"
done
diff=$(python3 "$src/tests/web/png_check.py" differ replay-a.png replay-b.png)
python3 -c "import sys; sys.exit(0 if float('$diff') > 0.002 else 1)" ||
  fail "screenshots at t=0.5 and t=2.5 do not differ ($diff)"
echo "replay screenshots differ in $diff of the pixels"

step "bad input"
[ "$(code "$url/runs/99")" = 404 ] && grep -q "no run named or numbered '99'" body.txt || fail "unknown run"
[ "$(code "$url/runs/1/generations/0/individuals/999")" = 404 ] && grep -q 'has no individual 999' body.txt ||
  fail "unknown individual"
[ "$(code -d state=stopped "$url/runs/1")" = 405 ] || fail "POST accepted"
cp runs.db damaged.db
python3 -c "f=open('damaged.db','r+b'); f.write(b'\x5a'*100)"
"$bin/evo-ctl" --db damaged.db status >/dev/null 2>ctl.err && fail "evo-ctl read a damaged file"
"$bin/evo-ctl" --db damaged.db serve --http 127.0.0.1:0 --url-file url2.txt >/dev/null 2>serve2.log &
pids+=($!)
for _ in $(seq 100); do [ -s url2.txt ] && break; sleep 0.1; done
url2=$(cat url2.txt)
message=$(sed 's/^evo-ctl: //' ctl.err)
[ "$(code "$url2/")" = 503 ] || fail "damaged file: expected 503"
python3 - "$message" <<'PY' || fail "damaged file: page lacks evo-ctl's message: $message"
import html, sys
assert html.escape(sys.argv[1], quote=True) in open('body.txt').read()
PY
[ "$(code "$url2/runs/1")" = 503 ] || fail "damaged file: server did not stay up"
rc=0
timeout 20 "$bin/evo-ctl" --db missing.db serve --http 127.0.0.1:0 2>/dev/null || rc=$?
[ "$rc" = 2 ] || fail "serve of a missing file: exit $rc, expected 2"

step "static report from file://"
"$bin/evo-ctl" --db runs.db report 1 --out report --replay-cache "$work/replays" >/dev/null
report=$(dom "file://$work/report/index.html" 8000)
grep -q 'data-ready="1"' <<<"$report" || fail "report: replay did not start from file://"
[ "$(grep -o 'data-series="best" data-points="'"$generations"'"' <<<"$report" | wc -l)" -ge 1 ] || fail "report: fitness plot"
grep -q ' href="/' report/index.html && fail "report links to a server"
"$bin/evo-ctl" --db runs.db plot 1 --svg plot.svg
grep -q '<polyline' plot.svg || fail "plot --svg"
"$bin/evo-worker" view --setup "$setup" --set task.episode_seconds=2 --out view.html >/dev/null
grep -q '<script src=\|<link rel="stylesheet" href=' view.html && fail "view page loads a file"
view=$(dom "file://$work/view.html" 8000)
grep -q 'data-ready="1"' <<<"$view" || fail "evo-worker view page did not start"

if [ -n "${SIMLOID_SHOTS_DIR:-}" ]; then
  cp run-page.png "$SIMLOID_SHOTS_DIR/run-page.png"
  shot "$url$best?t=${SIMLOID_SHOT_TIME:-3}" "$SIMLOID_SHOTS_DIR/replay.png" 1280,1500 8000
  echo "screenshots in $SIMLOID_SHOTS_DIR"
fi
echo "PASS ($(ls -d "$work"/load.* | wc -l) page loads, none left 127.0.0.1)"
