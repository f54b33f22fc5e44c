#!/usr/bin/env bash
# expect.sh CODE PATTERN CMD...: run CMD, require exit status CODE and PATTERN (an extended
# regular expression) somewhere in its standard output or standard error.
code=$1 pattern=$2
shift 2
out=$("$@" 2>&1)
status=$?
if [ "$status" -ne "$code" ]; then
  printf 'expected exit %s, got %s from: %s\n%s\n' "$code" "$status" "$*" "$out"
  exit 1
fi
if ! grep -Eq -- "$pattern" <<<"$out"; then
  printf 'output of %s does not match /%s/:\n%s\n' "$*" "$pattern" "$out"
  exit 1
fi
