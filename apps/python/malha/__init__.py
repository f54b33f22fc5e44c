"""Malha: elastically deformable surfaces (Terzopoulos's simplified model with seam-correct
operators, fixed points and sampled obstacles), from Python.

    import malha
    positions, faces = malha.read_mesh("data/meshes/uv_sphere.obj")
    problem = malha.Problem({"pressure": 0.8, "gravity": [0, 0, 0], "integrator": "quasi_newton",
                             "dt": 0.004}, positions=positions, faces=faces)
    sim = malha.Simulation(problem)
    sim.run(100, callback=lambda s: s.t < 0.2)   # returning False stops
    print(sim.positions.max(axis=0), sim.energy["stretch"])

malha.run_scene("scene.json", "out/dir", steps=100) runs a scene as `malha simulate` does (frames,
logs, summary.json, checkpoints, "integrator": "auto") and returns its summary as a dict.

A scene is a dict (or a path to a JSON file) with the keys of Malha's scene files; errors are
malha.Error and its kinds (InputError, OptionError, TopologyError, SolverError) with Malha's own
messages. Stepping releases the GIL; Ctrl-C stops a run between two steps.
"""
import json as _json

from ._malha import (Error, InputError, OptionError, TopologyError, SolverError, Problem, Simulation,
                     read_mesh, write_mesh, run_scene, set_threads, threads)

__all__ = ["Error", "InputError", "OptionError", "TopologyError", "SolverError", "Problem", "Simulation",
           "read_mesh", "write_mesh", "run_scene", "topology_report", "inspect", "set_threads", "threads"]


def topology_report(positions, faces, weld=None):
    """The topology report of a surface as a dict (what `malha inspect --json` prints), with a
    note when the other choice of welding changes its boundary loops, closure or genus.
    weld: None (no welding), "auto" (1e-6 of the bounding-box diagonal) or a tolerance."""
    from ._malha import topology_report_json
    return _json.loads(topology_report_json(positions, faces, weld))


def inspect(path, weld="auto"):
    """The topology report of an OFF or OBJ file, as `malha inspect PATH --json` (welded as a
    simulation welds it, unless weld=None: `--no-weld`)."""
    positions, faces = read_mesh(path)
    return topology_report(positions, faces, weld)
