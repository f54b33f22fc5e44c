"""The Python package against the program: meshes, reports and frames are the same numbers.
Run by CTest (python.pytest) with the build's package on PYTHONPATH, MALHA_EXE the program and
MALHA_DATA the data folder."""
import json
import os
import signal
import subprocess
import threading

import numpy as np
import pytest

import malha

DATA = os.environ["MALHA_DATA"]
EXE = os.environ["MALHA_EXE"]
SCENES = os.path.join(DATA, "scenes")


def test_meshes_round_trip_exactly(tmp_path):
    positions, faces = malha.read_mesh(os.path.join(DATA, "meshes", "uv_sphere.obj"))
    assert positions.shape[1] == 3 and positions.dtype == np.float64
    for ext in ("obj", "off"):
        path = str(tmp_path / f"sphere.{ext}")
        malha.write_mesh(path, positions, faces)
        p2, f2 = malha.read_mesh(path)
        assert np.array_equal(p2, positions)  # bit for bit: written with round-trip precision
        assert len(f2) == len(faces) and all(np.array_equal(a, b) for a, b in zip(f2, faces))


def test_mixed_faces_come_back_as_a_list(tmp_path):
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0.5, 0]], dtype=float) / 3.0
    faces = [[0, 1, 2, 3], [1, 4, 2]]
    path = str(tmp_path / "mixed.off")
    malha.write_mesh(path, positions, faces)
    p2, f2 = malha.read_mesh(path)
    assert np.array_equal(p2, positions)
    assert [list(f) for f in f2] == faces


@pytest.mark.parametrize("name,weld", [("cube.off", None), ("torus.off", "auto"), ("mobius.off", None),
                                       ("uv_sphere_seams.obj", "auto"), ("uv_sphere_seams.obj", None),
                                       ("meshes/genus2.off", "auto")])
def test_topology_report_equals_inspect(name, weld):
    path = os.path.join(DATA, name)
    args = [EXE, "inspect", path, "--json"] + (["--weld", weld] if weld else ["--no-weld"])
    expected = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    assert malha.inspect(path, weld=weld) == expected


def test_scene_frames_are_the_programs_bit_for_bit(tmp_path):
    scene = os.path.join(SCENES, "figure1_two_fixed_points.json")
    out = tmp_path / "f1"
    subprocess.run([EXE, "simulate", scene, "--out", str(out), "--steps", "12", "--every", "6", "--quiet"], check=True)
    sim = malha.Simulation(malha.Problem(scene))
    frames = []
    assert sim.run(12, callback=lambda s: frames.append(s.frame()) if s.steps % 6 == 0 else None) == 12
    for k, frame in enumerate(frames, start=1):
        written, _ = malha.read_mesh(str(out / f"frame_{k:05d}.obj"))
        assert np.array_equal(frame, written)


def test_a_surface_from_arrays_is_the_surface_from_its_file():
    mesh = os.path.join(DATA, "meshes", "uv_sphere.obj")
    scene = {"material": {"eta": 2.0, "density": 0.05, "damping": 0.2}, "gravity": [0, 0, 0], "pressure": 0.8,
             "integrator": "quasi_newton", "time_scheme": "bdf2", "dt": 0.004}
    positions, faces = malha.read_mesh(mesh)
    from_file = malha.Simulation(malha.Problem(dict(scene, surface={"mesh": mesh})))
    from_arrays = malha.Simulation(malha.Problem(dict(scene, surface={"weld": "auto"}), positions=positions, faces=faces))
    assert from_arrays.problem.seam_pairs == from_file.problem.seam_pairs
    from_file.run(5)
    from_arrays.run(5)
    assert np.array_equal(from_file.positions, from_arrays.positions)
    assert from_arrays.max_seam_gap == 0.0
    assert from_arrays.energy["stretch"] > 0  # the pressure has stretched it


def test_a_callback_that_stops_at_k_stops_at_k():
    sim = malha.Simulation(malha.Problem({"surface": {"rows": 6, "cols": 6}, "integrator": "explicit", "dt": 0.001}))
    assert sim.run(100, callback=lambda s: s.steps < 7) == 7
    assert sim.steps == 7
    assert sim.t == pytest.approx(0.007, rel=1e-12)


def test_bad_options_raise_with_their_key_path():
    with pytest.raises(malha.InputError, match=r"<scene>: material\.eta"):
        malha.Problem({"surface": {"kind": "plane"}, "material": {"eta": -1}})
    with pytest.raises(malha.InputError, match=r"surface\.rows"):
        malha.Problem({"surface": {"rows": 1}})
    with pytest.raises(malha.InputError, match=r"unknown key 'nope'|nope"):
        malha.Problem({"surface": {}, "nope": 1})
    with pytest.raises(malha.InputError, match=r"expected an \(N, 3\) array"):
        malha.Problem({}, positions=np.zeros((4, 2)), faces=[[0, 1, 2]])
    with pytest.raises(malha.InputError, match=r"vertex index 9 is outside"):
        malha.Problem({}, positions=np.zeros((4, 3)), faces=[[0, 1, 9]])
    with pytest.raises(malha.OptionError) as e:
        malha.Problem({}, positions=np.zeros((4, 3)))
    assert e.value.key_path == ""
    with pytest.raises(malha.InputError, match="cannot open"):
        malha.Problem(os.path.join(DATA, "no_such_scene.json"))
    assert issubclass(malha.SolverError, malha.Error)


def test_ctrl_c_stops_between_steps_and_leaves_a_consistent_state():
    sim = malha.Simulation(malha.Problem({"surface": {"rows": 12, "cols": 12}, "integrator": "explicit", "dt": 0.0005,
                                          "fixed": [{"node": [0, 0]}, {"node": [0, 11]}]}))
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.run(10 ** 8)
    timer.join()
    steps = sim.steps
    assert steps > 0
    assert sim.t == pytest.approx(steps * 0.0005, rel=1e-9)
    assert np.isfinite(sim.positions).all()
    assert sim.max_fixed_point_drift == 0.0
    sim.step()  # and it goes on
    assert sim.steps == steps + 1


def test_stepping_releases_the_gil():
    sim = malha.Simulation(malha.Problem({"surface": {"rows": 24, "cols": 24}, "integrator": "implicit", "dt": 0.01}))
    worker = threading.Thread(target=sim.run, args=(30,))
    count = 0
    worker.start()
    while worker.is_alive():
        count += 1
    worker.join()
    assert sim.steps == 30
    assert count > 1000  # this thread ran while the other stepped


def _rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_memory_does_not_grow_over_ten_thousand_steps():
    sim = malha.Simulation(malha.Problem({"surface": {"rows": 8, "cols": 8}, "integrator": "explicit", "dt": 0.0005,
                                          "fixed": [{"node": [0, 0]}]}))
    seen = []
    sim.run(1000, callback=lambda s: seen.append(float(s.positions[0, 1])))
    before = _rss_bytes()
    sim.run(10000, callback=lambda s: s.positions[3, 1] + s.energy["kinetic"] + s.last_step["substeps"])
    grown = _rss_bytes() - before
    assert sim.steps == 11000
    assert grown < 512 * 1024, f"resident memory grew by {grown} bytes over 10^4 steps"


def test_views_are_read_only_and_frames_are_copies():
    sim = malha.Simulation(malha.Problem({"surface": {"rows": 4, "cols": 4}}))
    with pytest.raises(ValueError):
        sim.positions[0, 0] = 1.0
    frame = sim.frame()
    frame[0, 0] = 42.0
    assert sim.frame()[0, 0] != 42.0


def test_run_scene_writes_what_the_program_writes(tmp_path):
    scene = os.path.join(SCENES, "figure1_two_fixed_points.json")
    subprocess.run([EXE, "simulate", scene, "--out", str(tmp_path / "cli"), "--steps", "30", "--quiet"], check=True)
    summary = malha.run_scene(scene, str(tmp_path / "py"), steps=30)
    with open(tmp_path / "cli" / "summary.json") as f:
        expected = json.load(f)
    timings = {"wall_seconds", "seconds_per_step", "assembly_seconds", "factorization_seconds", "solve_seconds",
               "collision_seconds"}
    assert {k: v for k, v in summary.items() if k not in timings} == {k: v for k, v in expected.items() if k not in timings}
    assert summary["complete"] and summary["steps"] == 30 and summary["max_fixed_point_drift"] == 0.0
    for name in ("frame_00005.obj", "frame_00005.off", "energy.csv", "steps.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    with pytest.raises(malha.Error, match="not empty"):
        malha.run_scene(scene, str(tmp_path / "py"), steps=1)
    with pytest.raises(malha.InputError, match="bad_scene.json: surface.rows"):
        malha.run_scene(os.path.join(DATA, "malformed", "bad_scene.json"), str(tmp_path / "bad"))


def test_contact_data_reads_as_the_summary_reports_it(tmp_path):
    scene = os.path.join(SCENES, "figure5_plane_onto_sphere.json")
    summary = malha.run_scene(scene, str(tmp_path / "f5"), steps=60)
    sim = malha.Simulation(malha.Problem(scene))
    sim.run(60)
    assert sim.contact["obstacles"] == summary["obstacles"] == 1
    assert sim.contact["substeps_taken"] == summary["substeps_taken"]
    assert sim.contact["projections"] == summary["contact_projections"]
    assert min(sim.min_obstacle_distance, summary["min_obstacle_distance"]) == summary["min_obstacle_distance"]


def test_uv_parameters_from_arrays_run_as_the_file(tmp_path):
    mesh = os.path.join(DATA, "meshes", "uv_sphere.obj")
    positions, faces, uv, face_uv = malha.read_mesh(mesh, uv=True)
    assert uv.shape[1] == 2 and len(face_uv) == len(faces)
    path = str(tmp_path / "again.obj")
    malha.write_mesh(path, positions, faces, uv, face_uv)
    p2, f2, uv2, fuv2 = malha.read_mesh(path, uv=True)
    assert np.array_equal(uv2, uv) and all(np.array_equal(a, b) for a, b in zip(fuv2, face_uv))
    with open(os.path.join(SCENES, "mesh_inflate_uv_sphere.json")) as f:
        scene = json.load(f)
    scene["surface"] = {"mesh": mesh, "parameters": "uv"}
    from_file = malha.Simulation(malha.Problem(scene))
    scene["surface"] = {"parameters": "uv"}
    from_arrays = malha.Simulation(malha.Problem(scene, positions=positions, faces=faces, uv=uv, face_uv=face_uv))
    from_file.run(4)
    from_arrays.run(4)
    assert np.array_equal(from_file.positions, from_arrays.positions)
    with pytest.raises(malha.InputError, match="texture coordinates"):
        malha.Problem(scene, positions=positions, faces=faces)
    bad = [list(f) for f in face_uv]
    bad[3][0] = len(uv)
    with pytest.raises(malha.InputError, match=r"face 3, corner 0"):
        malha.Problem(scene, positions=positions, faces=faces, uv=uv, face_uv=bad)
    assert malha.read_mesh(os.path.join(DATA, "cube.off"), uv=True)[2] is None
