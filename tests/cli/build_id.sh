#!/bin/bash
# The build id names the commit the binary was built from (issue noticed 2026-12-17: taken at
# configure time, it went stale in incremental builds). Usage: build_id.sh SOURCE_DIR EVO_WORKER
set -euo pipefail
src=$1 worker=$2
if ! commit=$(git -C "$src" rev-parse --short=12 HEAD 2>/dev/null); then
  echo "not a git checkout: nothing to compare"; exit 0
fi
id=$("$worker" --version)
echo "$id (HEAD $commit)"
case "$id" in
  *"+$commit."* | *"+$commit-dirty."*) ;;
  *) echo "FAIL: the build id does not name HEAD $commit; rebuild, or the commit is read at configure time"; exit 1 ;;
esac
# -dirty exactly when tracked files differ from HEAD.
if [ -n "$(git -C "$src" status --porcelain --untracked-files=no)" ]; then
  [[ "$id" == *"-dirty."* ]] || { echo "FAIL: tracked files differ from HEAD but the id is not -dirty"; exit 1; }
else
  [[ "$id" != *"-dirty."* ]] || { echo "FAIL: a clean tree built a -dirty id"; exit 1; }
fi
