#!/usr/bin/env bash
# durable.sh MALHA SCENES WORK: every file a run writes reaches the disk before it counts. Each
# rename of a temporary into place follows an fsync of the temporary and is followed by one of
# its directory; every log append is fsynced; --no-fsync makes none (a scratch run).
set -u
malha=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { printf 'FAIL durable: %s\n' "$*"; exit 1; }
# LeakSanitizer stops the world through ptrace, which strace holds (the sanitizer stage).
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
trace() { strace -f -qq -e trace=fsync,fdatasync,rename,renameat,renameat2 -o "$1" "$malha" simulate \
  "$scenes/figure1_two_fixed_points.json" --out "$2" --steps 12 --every 6 --quiet "${@:3}"; }
trace "$work/on.log" "$work/on" || fail "the run failed"
renames=$(grep -c 'rename' "$work/on.log")
# Frames 0, 6, 12 in OBJ and OFF, summary.json at least at the start and the end.
[ "$renames" -ge 8 ] || fail "only $renames renames: $(cat "$work/on.log")"
# fsync, rename, fsync (the directory): check the order around every rename.
awk '/fsync\(/ { if (after) { after = 0; dirs++ } else synced = 1; next }
     /rename/ { if (!synced) bad++; synced = 0; after = 1; renames++ }
     END { if (bad || after || dirs != renames) { printf "%d renames, %d unsynced, %d directory syncs\n", renames, bad, dirs; exit 1 } }' \
  "$work/on.log" || fail "a rename without its fsyncs: $(cat "$work/on.log")"
syncs=$(grep -c 'fsync(' "$work/on.log")
# Beyond the renames' two each: energy.csv's three rows and steps.csv's flushes.
[ "$syncs" -ge $((2 * renames + 3)) ] || fail "$syncs fsyncs for $renames renames"
trace "$work/off.log" "$work/off" --no-fsync || fail "the --no-fsync run failed"
! grep -q 'fsync(' "$work/off.log" || fail "--no-fsync still syncs: $(grep -c 'fsync(' "$work/off.log")"
cmp -s "$work/on/frame_00002.obj" "$work/off/frame_00002.obj" || fail "--no-fsync wrote other frames"
echo "ok durable: $renames renames, $syncs fsyncs"
