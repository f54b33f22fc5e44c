#!/usr/bin/env bash
# SIGTERM to `malha sweep --jobs 2` stops the entries it runs in processes of their own (none is
# left running), and the sweep exits 143 saying how to run the rest.
set -u
malha=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { printf 'FAIL sweep_signal: %s\n' "$*"; exit 1; }
# Two explicit entries of 200,000 and 100,000 steps: each takes far longer than the test waits.
"$malha" sweep "$scenes/figure1_two_fixed_points.json" --out "$work/s" --integrators explicit --dt 1e-5 2e-5 \
  --duration 2 --no-reference --no-charts --jobs 2 --quiet 2> "$work/err" & sweep=$!
for _ in $(seq 50); do
  [ "$(pgrep -f -- "--run $work/s --index" | wc -l)" -eq 2 ] && break
  sleep 0.1
done
[ "$(pgrep -f -- "--run $work/s --index" | wc -l)" -eq 2 ] || fail "the two entries did not start"
kill -TERM $sweep
wait $sweep; rc=$?
[ $rc -eq 143 ] || fail "expected exit 143, got $rc: $(cat "$work/err")"
sleep 0.2
left=$(pgrep -f -- "--run $work/s --index" | wc -l)
[ "$left" -eq 0 ] || { pkill -f -- "--run $work/s --index"; fail "$left entries still running after the sweep stopped"; }
grep -q "sweep interrupted by signal 15" "$work/err" || fail "message: $(cat "$work/err")"
echo "ok sweep_signal"
