#!/usr/bin/env bash
# run_directory.sh CASE MALHA SCENES WORK: the output directory keeps what a user has there.
#   setup_failure  a scene that fails set-up leaves the earlier run whole (--overwrite)
#   user_files     --overwrite removes the earlier run's files and keeps a user's, whatever the names
#   no_manifest    a file of someone else's where a frame would go is refused, not replaced
#   planted_tmp    a symlink planted at a temporary's old fixed name is never followed
#   killed_tmp     a temporary left by a killed run is removed by --overwrite
#   lock           a second run into a directory in use is refused with the first one's pid, also
#                  with the pid file deleted mid-run or listed in the manifest
#   replaced       a run whose directory is moved away and replaced mid-run stops with exit 2,
#                  writing at most the file it was writing into the new directory
#   signal         SIGTERM ends the run after a step: frame, summary "interrupted": true, exit 143
#   signal_in_step SIGTERM inside a 40-second step ends the run within 5 s, back at the step's
#                  start (checkpoint at step 0); stopped inside any step and resumed, a run
#                  gives frames and logs bit-identical to an uninterrupted run's; a second
#                  signal ends the run at once, leaving any checkpoint whole
#   inputs         a resume works from another working directory, and is refused once the mesh
#                  changed since the run started, or with another program version's checkpoint
#   resume         runs stopped at several steps and resumed give frames and energy log
#                  bit-identical to an uninterrupted run's
#   resume_paper_rows    the same with the paper's rows (an empty history state at step 10)
#   resume_self_contact  the same for a sphere crushed by a plate into contact with itself
#   resume_implicit  the same with BDF2 and the implicit integrator named by the fifth argument
#                    (quasi_newton_newton: quasi-Newton with the Newton initial Hessian)
set -u
case_=$1 malha=$2 scenes=$3 work=$4/$1${5:+_$5}
rm -rf "$work" && mkdir -p "$work"
fig1=$scenes/figure1_two_fixed_points.json
fail() { printf 'FAIL %s: %s\n' "$case_" "$*"; exit 1; }
run() { "$malha" simulate "$@" --quiet; }
# Waits (at most 120 s) until run directory $1 holds its first frame (or frame $3), while
# process $2 lives.
first_frame_of() {
  local i
  for i in $(seq 6000); do
    [ -e "$1/frame_${3:-00000}.obj" ] && return 0
    kill -0 "$2" 2>/dev/null || return 1
    sleep 0.02
  done
  return 1
}

case $case_ in
  setup_failure)
    run "$fig1" --out "$work/d" --steps 12 || fail "first run"
    before=$(ls "$work/d" | sort)
    # Every node fixed: refused at set-up (exit 2), after reading the scene, before any removal.
    fixed=""
    for m in 0 1 2; do for n in 0 1 2; do fixed="$fixed${fixed:+, }{\"node\": [$m, $n]}"; done; done
    printf '{"surface": {"rows": 3, "cols": 3}, "fixed": [%s]}\n' "$fixed" > "$work/all_fixed.json"
    out=$(run "$work/all_fixed.json" --out "$work/d" --overwrite 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "expected exit 2, got $rc: $out"
    grep -q "every vertex is fixed" <<<"$out" || fail "message: $out"
    [ "$(ls "$work/d" | sort)" = "$before" ] || fail "the earlier run lost files"
    ;;
  user_files)
    run "$fig1" --out "$work/d" --steps 20 --every 10 || fail "first run"
    echo mine > "$work/d/frame_reference.obj"
    echo mine > "$work/d/notes.txt"
    run "$fig1" --out "$work/d" --steps 10 --every 10 --overwrite || fail "second run"
    [ "$(cat "$work/d/frame_reference.obj")" = mine ] || fail "a user's frame_reference.obj was touched"
    [ -f "$work/d/notes.txt" ] || fail "a user's notes.txt was removed"
    [ ! -e "$work/d/frame_00002.obj" ] || fail "the earlier run's frame_00002.obj is still there"
    [ -f "$work/d/frame_00001.obj" ] && [ -f "$work/d/summary.json" ] || fail "the new run's files are missing"
    ;;
  no_manifest)
    mkdir -p "$work/d" && echo mine > "$work/d/frame_00000.obj"
    out=$(run "$fig1" --out "$work/d" --steps 1 --overwrite 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "expected exit 2, got $rc: $out"
    grep -q "not a file of an earlier malha run" <<<"$out" || fail "message: $out"
    [ "$(cat "$work/d/frame_00000.obj")" = mine ] || fail "someone else's frame_00000.obj was replaced"
    mkdir -p "$work/e/frame_00000.obj"  # a directory named like a frame
    out=$(run "$fig1" --out "$work/e" --steps 1 --overwrite 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "a directory named like a frame: expected exit 2, got $rc: $out"
    ;;
  planted_tmp)
    mkdir -p "$work/d" && echo precious > "$work/target"
    ln -s "$work/target" "$work/d/summary.json.tmp-malha"
    ln -s "$work/target" "$work/d/frame_00000.obj.tmp-malha"
    run "$fig1" --out "$work/d" --steps 1 --overwrite || fail "run"
    [ "$(cat "$work/target")" = precious ] || fail "the symlink's target was overwritten"
    ;;
  killed_tmp)
    run "$fig1" --out "$work/d" --steps 1 || fail "first run"
    echo partial > "$work/d/frame_00001.obj.AbC123.tmp-malha"
    run "$fig1" --out "$work/d" --steps 1 --overwrite || fail "second run"
    ls "$work/d" | grep -q 'tmp-malha$' && fail "a killed run's temporary is still there"
    ;;
  lock)
    "$malha" simulate "$fig1" --out "$work/d" --steps 400000 --every 100000 --quiet & first=$!
    sleep 1
    out=$(run "$fig1" --out "$work/d" --steps 1 --overwrite 2>&1); rc=$?
    kill -TERM $first; wait $first
    [ $rc -eq 2 ] || fail "expected exit 2, got $rc: $out"
    grep -q "another malha run (process $first)" <<<"$out" || fail "message: $out"
    # The lock is the directory's own: deleting the pid file mid-run, or a manifest edited to
    # list it, lets no second run in.
    "$malha" simulate "$fig1" --out "$work/e" --steps 400000 --every 100000 --quiet & first=$!
    sleep 1
    rm -f "$work/e/.malha-lock"
    out=$(run "$fig1" --out "$work/e" --steps 1 --overwrite 2>&1); rc=$?
    echo .malha-lock >> "$work/e/.malha-manifest"
    out2=$(run "$fig1" --out "$work/e" --steps 1 --overwrite 2>&1); rc2=$?
    kill -TERM $first; wait $first
    [ $rc -eq 2 ] && [ $rc2 -eq 2 ] || fail "with the pid file deleted or listed: exits $rc, $rc2: $out $out2"
    grep -q "another malha run" <<<"$out" || fail "message: $out"
    [ -e "$work/e/frame_00000.obj" ] || fail "the running run's first frame was removed"
    ;;
  replaced)
    "$malha" simulate "$fig1" --out "$work/d" --steps 400000 --every 200 --quiet 2>"$work/err" & first=$!
    first_frame_of "$work/d" $first 00001 || fail "the run never wrote its second frame"
    mv "$work/d" "$work/moved" && mkdir "$work/d"
    wait $first; rc=$?
    [ $rc -eq 2 ] || fail "expected exit 2, got $rc"
    grep -q "$work/d: the run directory was moved, removed or replaced" "$work/err" || fail "message: $(cat "$work/err")"
    # The check comes before each file: one being written as the directory moved may land in
    # the new one (with its manifest line), nothing after it.
    [ "$(ls -A "$work/d" | wc -l)" -le 2 ] || fail "new directory: $(ls -A "$work/d" | tr '\n' ' ')"
    [ -e "$work/moved/frame_00001.obj" ] || fail "the first run's frames are not where it started"
    ;;
  signal)
    "$malha" simulate "$fig1" --out "$work/d" --steps 400000 --every 100000 --quiet 2>/dev/null & pid=$!
    sleep 1
    kill -TERM $pid; wait $pid; rc=$?
    [ $rc -eq 143 ] || fail "expected exit 143, got $rc"
    grep -q '"interrupted": true' "$work/d/summary.json" || fail "summary does not say interrupted"
    n=$(ls "$work/d" | grep -c '^frame_.*\.obj$')
    [ "$n" -eq 2 ] || fail "expected the first frame and the interrupted step's frame, got $n"
    ;;
  signal_in_step)
    # A sheet thrown at 2 km/s onto a sampled plane: its first step takes 80,000 contact substeps.
    long=$work/long.json
    cat > "$long" <<'JSON'
{"surface": {"kind": "plane", "rows": 48, "cols": 48}, "material": {"density": 0.02, "damping": 0.04},
 "dt": 0.1, "steps": 2, "initial": {"velocity": [0, -2000, 0]}, "integrator": "quasi_newton",
 "max_substeps": 1000000, "max_step_iterations": 10000000,
 "obstacles": [{"kind": "plane", "point": [0, -0.05, 0], "normal": [0, 1, 0], "size": 3}],
 "output": {"every": 1}}
JSON
    "$malha" simulate "$long" --out "$work/d" --checkpoint-every 1 --quiet 2>"$work/err" & pid=$!
    # The first frame is written just before the first step starts: under a sanitizer the
    # start-up alone can take seconds, so a fixed sleep could land before any step.
    first_frame_of "$work/d" $pid || fail "the long run never wrote its first frame"
    sleep 1
    t0=$(date +%s.%N); kill -TERM $pid; wait $pid; rc=$?; t1=$(date +%s.%N)
    [ $rc -eq 143 ] || fail "expected exit 143, got $rc: $(cat "$work/err")"
    awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a < 5) }' || fail "took $t0 -> $t1 to stop"
    grep -q '"interrupted": true' "$work/d/summary.json" || fail "summary does not say interrupted"
    grep -q '"abandoned_step": 1,' "$work/d/summary.json" || fail "summary: $(grep '"abandoned_step"' "$work/d/summary.json")"
    grep -q '"steps": 0,' "$work/d/summary.json" || fail "summary: $(grep '"steps"' "$work/d/summary.json")"
    grep -Eq '"step": ?0[,}]' "$work/d/checkpoint.json" || fail "no checkpoint at step 0"
    grep -q "after step 0" "$work/err" || fail "message: $(cat "$work/err")"
    # Twice: the second signal ends the process while the first one's files are written.
    "$malha" simulate "$long" --out "$work/e" --checkpoint-every 1 --quiet 2>/dev/null & pid=$!
    sleep 1
    kill -TERM $pid; kill -TERM $pid; wait $pid; rc=$?
    [ $rc -eq 143 ] || fail "two signals: expected exit 143, got $rc"
    if [ -e "$work/e/checkpoint.json" ]; then
      run --resume "$work/e" --steps 0 || fail "two signals: the checkpoint left does not resume"
    fi
    # Steps of about 0.4 s (450 substeps each), stopped inside the second and resumed.
    sed 's/"rows": 48, "cols": 48/"rows": 40, "cols": 40/; s/-2000/-60/; s/"steps": 2/"steps": 4/; s/"dt": 0.1/"dt": 0.02/' \
      "$long" > "$work/short.json"
    run "$work/short.json" --out "$work/whole" || fail "uninterrupted run"
    # Until a signal lands inside a step (the summary's abandoned_step), at most three tries.
    for wait in 0.1 0.2 0.05; do
      rm -rf "$work/part"
      "$malha" simulate "$work/short.json" --out "$work/part" --checkpoint-every 2 --quiet 2>/dev/null & pid=$!
      first_frame_of "$work/part" $pid || fail "the short run never wrote its first frame"
      sleep $wait
      kill -TERM $pid; wait $pid; rc=$?
      [ $rc -eq 143 ] || fail "short run: expected exit 143, got $rc"
      grep -q '"abandoned_step": [0-9]' "$work/part/summary.json" && break
    done
    grep -q '"abandoned_step": [0-9]' "$work/part/summary.json" || fail "no signal landed inside a step"
    run --resume "$work/part" || fail "resume"
    for f in "$work"/whole/frame_*.obj "$work/whole/energy.csv" "$work/whole/steps.csv" "$work/whole/frames.csv"; do
      cmp -s "$f" "$work/part/$(basename "$f")" || fail "stopped and resumed: $(basename "$f") differs"
    done
    ;;
  resume_paper_rows)
    # The paper's rows keep no factor state: an empty history entry after step 0 resumes.
    sed '1s/{/{"constraints": "paper_rows", /' "$fig1" > "$work/rows.json"
    run "$work/rows.json" --out "$work/whole" --steps 24 --every 6 || fail "uninterrupted run"
    run "$work/rows.json" --out "$work/part" --steps 10 --every 6 --checkpoint-every 5 || fail "first part"
    run --resume "$work/part" --steps 24 || fail "resume"
    for f in "$work"/whole/frame_*.obj "$work/whole/energy.csv" "$work/whole/steps.csv" "$work/whole/frames.csv"; do
      cmp -s "$f" "$work/part/$(basename "$f")" || fail "resumed: $(basename "$f") differs"
    done
    ;;
  resume | resume_implicit)
    # Contact, substeps, friction: every piece of state; ParaView frames too (frames.pvd is
    # continued, not restarted).
    scene=$work/scene.json
    sed 's/"output": {/"output": {"formats": ["obj", "vtu"], /' "$scenes/figure5_plane_onto_sphere.json" > "$scene"
    if [ "$case_" = resume_implicit ]; then
      # BDF2's previous step and Newton's reused factorization are state too.
      # quasi_newton_newton: quasi-Newton with the Newton initial Hessian, whose stale factor
      # is state as well.
      integrator=${5:?integrator} hessian=""
      if [ "$integrator" = quasi_newton_newton ]; then integrator=quasi_newton hessian='"initial_hessian": "newton", '; fi
      sed -i "1s/{/{\"integrator\": \"$integrator\", $hessian\"time_scheme\": \"bdf2\", /" "$scene"
    fi
    grep -q '"vtu"' "$scene" || fail "the scene did not get its vtu format"
    run "$scene" --out "$work/whole" --steps 60 --every 6 || fail "uninterrupted run"
    for stop in 1 13 24 37; do
      run "$scene" --out "$work/part$stop" --steps $stop --every 6 --checkpoint-every 5 || fail "run to $stop"
      run --resume "$work/part$stop" --steps 60 || fail "resume after $stop"
      for f in "$work"/whole/frame_*.obj "$work"/whole/frame_*.vtu "$work/whole/frames.pvd" "$work/whole/energy.csv" "$work/whole/steps.csv" "$work/whole/frames.csv"; do
        cmp -s "$f" "$work/part$stop/$(basename "$f")" || fail "stopped at $stop: $(basename "$f") differs"
      done
      [ "$(ls "$work/part$stop" | grep -c '^frame_.*\.obj$')" = "$(ls "$work/whole" | grep -c '^frame_.*\.obj$')" ] ||
        fail "stopped at $stop: a different number of frames"
      grep -q '"resumed_from_step"' "$work/part$stop/summary.json" || fail "summary does not say it resumed"
    done
    out=$(run --resume "$work/nothing_here" 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "resume without a checkpoint: expected exit 2, got $rc: $out"
    ;;
  resume_self_contact)
    # Self-contact starts at step 81: stops before it and inside it.
    scene=$scenes/self_sphere_crushed.json
    run "$scene" --out "$work/whole" --steps 110 --every 10 || fail "uninterrupted run"
    grep -q '"most_close_pairs": [1-9]' "$work/whole/summary.json" || fail "the sphere never touched itself"
    for stop in 1 84 97; do
      run "$scene" --out "$work/part$stop" --steps $stop --every 10 --checkpoint-every 5 || fail "run to $stop"
      run --resume "$work/part$stop" --steps 110 || fail "resume after $stop"
      for f in "$work"/whole/frame_*.obj "$work/whole/energy.csv" "$work/whole/steps.csv" "$work/whole/frames.csv"; do
        cmp -s "$f" "$work/part$stop/$(basename "$f")" || fail "stopped at $stop: $(basename "$f") differs"
      done
    done
    out=$(run --resume "$work/nothing_here" 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "resume without a checkpoint: expected exit 2, got $rc: $out"
    ;;
  inputs)
    # A resume runs over the files the run started with, from any working directory.
    mkdir -p "$work/scene"
    cp "$scenes/../uv_sphere_seams.obj" "$work/scene/mesh.obj"
    printf '{"surface": {"mesh": "mesh.obj"}, "fixed": [{"vertex": 0}], "material": {"eta": 1, "density": 0.02}, "dt": 0.005}\n' \
      > "$work/scene/s.json"
    (cd "$work/scene" && run s.json --out "$work/r" --steps 10 --checkpoint-every 5) || fail "first part"
    (cd / && run --resume "$work/r" --steps 20) || fail "resume from another working directory"
    run "$work/scene/s.json" --out "$work/r2" --steps 10 --checkpoint-every 5 || fail "second run"
    sed -i 's/^v \([-0-9.e]*\) /v 1.01 /' "$work/scene/mesh.obj"
    out=$(run --resume "$work/r2" --steps 20 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "resume over a changed mesh: expected exit 2, got $rc: $out"
    grep -q "mesh.obj changed since the run started" <<<"$out" || fail "message: $out"
    # Another program's checkpoint (its version edited): refused, naming both versions.
    sed -i 's/"malha_version":"[^"]*"/"malha_version":"0.0.9"/' "$work/r/checkpoint.json"
    out=$(run --resume "$work/r" --steps 30 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "resume with another version's checkpoint: expected exit 2, got $rc: $out"
    grep -q "malha_version: written by malha '0.0.9', this is" <<<"$out" || fail "message: $out"
    ;;
  *) fail "unknown case" ;;
esac
echo "ok $case_"
