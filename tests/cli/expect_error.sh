#!/usr/bin/env bash
# Runs `rivulet ARGS...` in a fresh empty directory and checks that it fails cleanly:
#   expect_error.sh RIVULET EXIT_CODE STDERR_REGEX ARGS...
# - the exit code is EXIT_CODE;
# - stderr matches STDERR_REGEX (grep -E);
# - nothing was written: the directory is still empty (no out/<scene>, no partial file), apart from the
#   file "blocker" that unwritable-output tests point --out below.
# "@TMP@" in ARGS is replaced by that directory.
set -u
rivulet="$1" expected_rc="$2" regex="$3"
shift 3
base="$(mktemp -d)"
trap 'rm -rf "$base"' EXIT
work="$base/work"
mkdir "$work"
touch "$work/blocker"   # a plain file: nothing can be created below it
args=()
for a in "$@"; do args+=("${a//@TMP@/$work}"); done
(cd "$work" && "$rivulet" "${args[@]}") >"$base/stdout" 2>"$base/stderr"
rc=$?
status=0
if [ "$rc" != "$expected_rc" ]; then
  echo "FAIL: exit code $rc, expected $expected_rc"; status=1
fi
if ! grep -Eq -- "$regex" "$base/stderr"; then
  echo "FAIL: stderr does not match /$regex/"; status=1
fi
left="$(cd "$work" && find . -mindepth 1 ! -name blocker)"
if [ -n "$left" ]; then
  echo "FAIL: files were written:"; echo "$left"; status=1
fi
echo "--- stderr:"; cat "$base/stderr"
echo "--- stdout:"; cat "$base/stdout"
exit $status
