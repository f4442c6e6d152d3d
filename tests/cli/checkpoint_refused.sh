#!/usr/bin/env bash
# `rivulet resume` refuses a checkpoint it cannot continue, with exit code 2, a message naming the file and
# what is wrong, and the output directory left as it was:
#   checkpoint_refused.sh RIVULET
# a directory without a checkpoint, a corrupted payload (one byte flipped), a truncated file, another
# format version, another Rivulet version, a file that is no checkpoint, and --until before the checkpoint.
set -euo pipefail
rivulet="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3

"$rivulet" run dam_break_2d --until 0.04 --every 0.02 --format csv --threads 1 --quiet \
  --set particle_spacing=0.0146 --checkpoint-every 0.02 --out "$tmp/good" >/dev/null || fail "run exited with $?"
ckpt=checkpoint/checkpoint.bin
[ -f "$tmp/good/$ckpt" ] || fail "no $ckpt"
version="$("$rivulet" --version | awk '{print $2}')"

# damage NAME PYTHON: a copy of the run in $tmp/NAME whose checkpoint bytes b the Python code changes.
damage() {
  cp -r "$tmp/good" "$tmp/$1"
  "$py" - "$tmp/$1/$ckpt" <<PY
import sys
p = sys.argv[1]
b = bytearray(open(p, 'rb').read())
$2
open(p, 'wb').write(bytes(b))
PY
}
# refused NAME REGEX [ARGS...]: resume of $tmp/NAME exits 2, stderr matches REGEX, nothing changed.
refused() {
  local name="$1" regex="$2"; shift 2
  local before after
  before="$(cd "$tmp/$name" && find . -type f -exec md5sum {} + | sort)"
  rc=0; "$rivulet" resume "$tmp/$name" "$@" >"$tmp/stdout" 2>"$tmp/stderr" || rc=$?
  [ "$rc" = 2 ] || { cat "$tmp/stderr"; fail "$name: exit code $rc, expected 2"; }
  grep -Eq -- "$regex" "$tmp/stderr" || { cat "$tmp/stderr"; fail "$name: stderr does not match /$regex/"; }
  after="$(cd "$tmp/$name" && find . -type f -exec md5sum {} + | sort)"
  [ "$before" = "$after" ] || fail "$name: the output directory changed"
  echo "ok $name: $(cat "$tmp/stderr")"
}

mkdir "$tmp/empty"
refused empty "empty/checkpoint/checkpoint\.bin: no checkpoint \(\`rivulet run \.\.\. --checkpoint-every SECONDS\` writes one\)"
damage corrupted "b[-50] ^= 0x01"
refused corrupted "corrupted/checkpoint/checkpoint\.bin: corrupted: the payload's CRC-32 is 0x[0-9a-f]{8}, the header says 0x[0-9a-f]{8}"
damage truncated "b = b[:len(b) - 1000]"
refused truncated "truncated/checkpoint/checkpoint\.bin: truncated: the header gives [0-9]+ payload bytes, the file has [0-9]+"
damage format "b[8] = 2"
refused format "format/checkpoint/checkpoint\.bin: checkpoint format version 2; this build reads version 1 only"
damage version "i = b.index(b'$version'); b[i:i + len('$version')] = b'9' * len('$version')"
refused version "version/checkpoint/checkpoint\.bin: written by Rivulet 9+; this is Rivulet $version \(a checkpoint continues only in the version that wrote it\)"
damage not_a_checkpoint "b = bytearray(b'{\"version\": 1}')"
refused not_a_checkpoint "not_a_checkpoint/checkpoint/checkpoint\.bin: not a Rivulet checkpoint"
cp -r "$tmp/good" "$tmp/early"
refused early "--until 0\.01 is not after the time of .*early/checkpoint/checkpoint\.bin, t = 0\.04 s" --until 0.01
refused good "good/checkpoint/checkpoint\.bin is at the run's end time, t = 0\.04 s: nothing to resume"
echo "OK"
