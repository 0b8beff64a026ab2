#!/usr/bin/env bash
# cmake/GitCommit.cmake: the checkout's commit, and "unknown" outside a git
# checkout (a tarball), also one unpacked inside some other repository.
#   git_commit_test.sh SOURCE_DIR
set -euo pipefail
source=$(realpath "$1")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
commit_of() { cmake -DSOURCE_DIR="$1" -P "$source/cmake/GitCommit.cmake" 2>&1; }
fail() { echo "git_commit_test: $*" >&2; exit 1; }

if [ "$(git -C "$source" rev-parse --show-toplevel 2>/dev/null)" = "$source" ]; then
  [[ $(commit_of "$source") =~ ^[0-9a-f]{12}(-dirty)?$ ]] || fail "source: $(commit_of "$source")"
else
  [ "$(commit_of "$source")" = unknown ] || fail "source, not a checkout: $(commit_of "$source")"
fi
command -v git >/dev/null || { echo "git_commit_test: no git, checkouts not tried"; exit 0; }
mkdir "$scratch/tarball"
[ "$(commit_of "$scratch/tarball")" = unknown ] || fail "tarball: $(commit_of "$scratch/tarball")"
git init -q "$scratch/repo"
mkdir "$scratch/repo/unpacked"
git -C "$scratch/repo" -c user.name=t -c user.email=t@t commit -q --allow-empty -m one
[ "$(commit_of "$scratch/repo/unpacked")" = unknown ] || fail "inside another repository"
want=$(git -C "$scratch/repo" rev-parse --short=12 HEAD)
[ "$(commit_of "$scratch/repo")" = "$want" ] || fail "repo: $(commit_of "$scratch/repo") != $want"
touch "$scratch/repo/new" && git -C "$scratch/repo" add new
[ "$(commit_of "$scratch/repo")" = "$want-dirty" ] || fail "dirty: $(commit_of "$scratch/repo")"
echo "git_commit_test: ok"
