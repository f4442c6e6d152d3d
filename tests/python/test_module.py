"""The rivulet Python module against the `rivulet` command line and the core's contracts.

Run by ctest (tests/python.cmake) as `python3 -m pytest -q tests/python` with PYTHONPATH=build/python and
RIVULET_CLI=build/bin/rivulet, under the interpreter the module was built for (Debian's /usr/bin/python3).
Scenes are coarse (8 mm spacing, about 650 particles) so that every test takes well under a second.
"""
import csv
import json
import os
import subprocess
import threading

import numpy as np
import pytest

import rivulet

CLI = os.environ.get("RIVULET_CLI", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin", "rivulet"))
SPACING = 0.008
COARSE = {"particle_spacing": SPACING}
# Two probes of the kinds the core has, to compare probes.csv as well.
PROBES = {"probes.0.name": "P1", "probes.0.position": [0.584, 0.003],
          "probes.1.name": "H1", "probes.1.kind": "height", "probes.1.position": [0.1]}


def run_cli(out, *args):
    """`rivulet run ARGS --out OUT --quiet`; returns the completed process (raises on a non-zero exit)."""
    cmd = [CLI, "run", *args, "--out", str(out), "--quiet"]
    return subprocess.run(cmd, check=True, capture_output=True, text=True)


def read_rows(path):
    """A CSV file's rows as dicts of the printed strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def set_args(overrides):
    """--set arguments for a dict of overrides, values as JSON (the module's own conversion)."""
    args = []
    for key, value in overrides.items():
        args += ["--set", "%s=%s" % (key, json.dumps(value))]
    return args


def in_id_order(sim):
    """x, y, vx, vy, density, pressure per particle in id order: the columns of a CLI CSV frame (2D)."""
    order = np.argsort(sim.ids)
    return np.column_stack([sim.positions[order], sim.velocities[order], sim.densities[order],
                            sim.pressures[order]])


def test_same_state_as_cli_bit_for_bit(tmp_path):
    interval, until = 0.05, 0.15
    overrides = dict(COARSE, **PROBES)
    run_cli(tmp_path, "dam_break_2d", *set_args(overrides), "--until", repr(until), "--every", repr(interval),
            "--format", "csv", "--threads", "1")
    stats_rows = read_rows(tmp_path / "stats.csv")
    probe_rows = read_rows(tmp_path / "probes.csv")
    sim = rivulet.Simulation("dam_break_2d", overrides=overrides, threads=1)
    assert len(stats_rows) == 4
    for k, row in enumerate(stats_rows):
        if k:
            sim.advance_to(min(k * interval, until))  # the CLI's frame instants (run_command.cpp)
        frame = np.loadtxt(tmp_path / ("frame_%05d.csv" % k), delimiter=",", skiprows=1)
        # A frame prints each float32 with 9 significant digits, which read back to the same float32.
        np.testing.assert_array_equal(frame.astype(np.float32), in_id_order(sim))
        # stats.csv and probes.csv round; compare what they print with the module's value printed alike.
        s = sim.stats()
        assert row["time"] == "%.10g" % s["time"]
        assert int(row["step"]) == s["step"]
        assert int(row["particles"]) == s["particles"] == sim.fluid_count
        for key, fmt in (("dt", "%.6g"), ("density_error_avg", "%.6g"), ("density_error_max", "%.6g"),
                         ("kinetic_energy", "%.12g"), ("potential_energy", "%.12g"), ("max_speed", "%.6g")):
            assert row[key] == fmt % s[key], key
        probes = sim.probe_values()
        assert list(probes) == ["P1", "H1"]
        for name, value in probes.items():
            assert probe_rows[k][name] == "%.9g" % value, name
    # The module's stats carry every stats.csv column, in order.
    assert list(sim.stats())[:len(stats_rows[0])] == list(stats_rows[0])


def test_arrays_shapes_dtypes_and_units():
    sim = rivulet.Simulation("dam_break_2d", overrides=COARSE, threads=1)
    sim.advance_to(0.05)
    n, b = sim.fluid_count, sim.boundary_count
    assert n > 0 and b > 0 and sim.dimension == 2
    for name, shape, dtype in (("positions", (n, 2), np.float32), ("velocities", (n, 2), np.float32),
                               ("densities", (n,), np.float32), ("pressures", (n,), np.float32),
                               ("ids", (n,), np.uint32), ("boundary_positions", (b, 2), np.float32)):
        a = getattr(sim, name)
        assert a.shape == shape and a.dtype == dtype, name
    assert np.array_equal(np.sort(sim.ids), np.arange(n))
    # Units: the core's energies (double sums) from the arrays, kg/m * (m/s)^2 and kg/m * m/s^2 * m (J/m in 2D).
    m, v, x = sim.particle_mass, sim.velocities.astype(np.float64), sim.positions.astype(np.float64)
    s = sim.stats()
    # Same float inputs summed in another order: agreement to rounding of double sums.
    assert 0.5 * m * np.sum(v * v) == pytest.approx(s["kinetic_energy"], rel=1e-9)
    assert m * 9.81 * np.sum(x[:, 1]) == pytest.approx(s["potential_energy"], rel=1e-6)
    assert np.max(np.linalg.norm(v, axis=1)) == pytest.approx(s["max_speed"], rel=1e-6)
    assert sim.field("speed") == pytest.approx(np.linalg.norm(v, axis=1), rel=1e-6, abs=1e-7)
    np.testing.assert_array_equal(sim.field("density"), sim.densities)
    lo, hi = sim.scene["domain"]["min"], sim.scene["domain"]["max"]
    assert np.all(x >= lo) and np.all(x <= hi)
    assert sim.time == pytest.approx(0.05, abs=1e-7)  # within solver.dt_min of the target


def test_copies_and_boundary_view():
    sim = rivulet.Simulation("dam_break_2d", overrides=COARSE, threads=1)
    x0 = sim.positions
    boundary = sim.boundary_positions
    assert not boundary.flags.writeable and not boundary.flags.owndata
    kept = boundary.copy()
    sim.advance_to(0.05)
    assert not np.array_equal(x0, sim.positions)  # a copy, not a view of the moving particles
    del sim
    np.testing.assert_array_equal(boundary, kept)  # the view keeps the simulation alive
    with pytest.raises(ValueError):
        boundary[0, 0] = 1.0


def test_three_dimensions():
    sim = rivulet.Simulation("dam_break_3d_small", overrides={"particle_spacing": 0.0292}, threads=2)
    sim.step()
    assert sim.dimension == 3
    assert sim.positions.shape == (sim.fluid_count, 3) and sim.velocities.shape == (sim.fluid_count, 3)
    assert sim.boundary_positions.shape == (sim.boundary_count, 3)
    assert len(sim.stats()["momentum"]) == 3


def test_bad_key_raises_with_the_core_message(tmp_path):
    bad = {"fluid.viscosty.alpha": 0.1}
    with pytest.raises(ValueError) as err:
        rivulet.Simulation("dam_break_2d", overrides=bad)
    assert 'unknown key "fluid.viscosty" (did you mean "fluid.viscosity"?)' in str(err.value)
    cli = subprocess.run([CLI, "run", "dam_break_2d", *set_args(bad), "--out", str(tmp_path / "x")],
                         capture_output=True, text=True)
    assert cli.returncode == 2
    assert cli.stderr.strip() == "rivulet: " + str(err.value)
    with pytest.raises(ValueError, match=r'dam_break_2d\.json: --set particle_spacing="fine": expected a number in \(0, 1\] m, got "fine"'):
        rivulet.Simulation("dam_break_2d", overrides={"particle_spacing": "fine"})
    with pytest.raises(ValueError, match=r'scene dict: unknown key "partcle_spacing"'):
        rivulet.Simulation({"version": 1, "partcle_spacing": 0.01})
    with pytest.raises(ValueError, match=r'no such scene file.*did you mean "dam_break_2d"'):
        rivulet.Simulation("dam_brake_2d")
    with pytest.raises(TypeError):
        rivulet.Simulation(42)
    with pytest.raises(ValueError, match="threads"):
        rivulet.Simulation("dam_break_2d", overrides=COARSE, threads=-1)


def test_scene_dict_and_path_give_the_same_simulation(tmp_path):
    scene = rivulet.load_scene("dam_break_2d", COARSE)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    a = rivulet.Simulation(scene)
    b = rivulet.Simulation(path)
    c = rivulet.Simulation("dam_break_2d", overrides=["particle_spacing=0.008"])
    for sim in (a, b, c):
        sim.advance_to(0.02)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.positions, c.positions)
    assert b.source == str(path) and a.source == "scene dict"


def test_update_runtime_parameters():
    sim = rivulet.Simulation("dam_break_2d", overrides=COARSE, threads=1)
    sim.update({"fluid.viscosity.alpha": 0.05, "gravity": np.array([0.0, -5.0])})
    assert sim.scene["fluid"]["viscosity"]["alpha"] == 0.05
    assert sim.scene["gravity"] == [0.0, -5.0]
    with pytest.raises(ValueError, match="particle_spacing cannot change while the simulation runs"):
        sim.update({"particle_spacing": 0.004})
    with pytest.raises(ValueError, match=r"--set fluid\.viscosity\.alpha=-1: expected a number in \[0, 10\], got -1"):
        sim.update({"fluid.viscosity.alpha": -1})
    assert sim.scene["fluid"]["viscosity"]["alpha"] == 0.05  # a refused update changes nothing


def test_two_simulations_stay_independent():
    targets = (0.01, 0.02, 0.03, 0.04, 0.05)
    a = rivulet.Simulation("dam_break_2d", overrides=COARSE, threads=1)
    b = rivulet.Simulation("dam_break_2d", overrides=COARSE, threads=1)
    other = rivulet.Simulation("dam_break_2d", overrides=dict(COARSE, gravity=[0, -20]), threads=1)
    x0 = b.positions
    for t in targets:
        a.advance_to(t)
    assert b.time == 0.0 and np.array_equal(b.positions, x0)
    # Interleaved with a different scene, b gives what a gave alone.
    for t in targets:
        b.advance_to(t)
        other.advance_to(t)
    np.testing.assert_array_equal(in_id_order(a), in_id_order(b))
    assert not np.array_equal(in_id_order(a), in_id_order(other))


def test_python_user_force_changes_momentum_as_newton_says():
    # A block at rest in zero gravity, far from the walls: only the user force acts on the whole.
    scene = rivulet.load_scene("dam_break_2d", dict(COARSE, gravity=[0, 0]))
    scene["domain"] = {"min": [0, 0], "max": [0.4, 0.4]}
    scene["fluid_blocks"] = [{"min": np.array([0.15, 0.15]), "max": [np.float32(0.25), 0.25]}]  # NumPy in a dict
    sim = rivulet.Simulation(scene, threads=1)
    accel = np.array([1.0, 0.5], dtype=np.float32)
    calls = []

    def push(t, x, v, ids):
        calls.append(t)
        assert x.shape == v.shape == (len(ids), 2)
        return np.broadcast_to(accel, x.shape)

    sim.set_user_force(push)
    steps = sim.advance_to(0.05)
    assert len(calls) == steps == sim.step_count
    mass = sim.particle_mass * sim.fluid_count
    # Pair forces cancel (symmetric pressure and viscosity), so momentum = M a t; 1e-4 covers float32 rounding.
    assert sim.stats()["momentum"] == pytest.approx(list(mass * accel * sim.time), rel=1e-4)
    sim.set_user_force(None)
    p = sim.stats()["momentum"]
    sim.advance_to(0.06)
    assert sim.stats()["momentum"] == pytest.approx(p, rel=1e-4)


def test_user_force_errors_are_raised_after_the_step():
    sim = rivulet.Simulation("dam_break_2d", overrides=COARSE, threads=1)

    def broken(t, x, v, ids):
        raise KeyError("boom")

    sim.set_user_force(broken)
    with pytest.raises(KeyError, match="boom"):
        sim.advance_to(0.05)
    assert sim.step_count == 1  # the step it failed in, taken without its accelerations
    sim.set_user_force(lambda t, x, v, ids: np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"user force: expected None or an array of shape \(\d+, 2\)"):
        sim.step()
    with pytest.raises(TypeError):
        sim.set_user_force(3)


def test_pointer_force_pushes_outwards():
    scene = rivulet.load_scene("dam_break_2d", dict(COARSE, gravity=[0, 0]))
    scene["domain"] = {"min": [0, 0], "max": [0.4, 0.4]}
    scene["fluid_blocks"] = [{"min": [0.1, 0.1], "max": [0.3, 0.3]}]
    sim = rivulet.Simulation(scene, threads=1)
    center = np.array([0.2, 0.2])
    sim.set_pointer_force(center, radius=0.05, strength=50.0)
    sim.advance_to(0.02)
    r = sim.positions - center
    near = np.linalg.norm(r, axis=1) < 0.05
    radial = np.sum(sim.velocities[near] * r[near], axis=1)
    assert near.any() and np.mean(radial) > 0
    with pytest.raises(ValueError, match="center: expected 2 numbers"):
        sim.set_pointer_force([0.1, 0.2, 0.3])


def test_gil_is_released_while_stepping():
    sim = rivulet.Simulation("dam_break_2d", overrides={"particle_spacing": 0.004}, threads=1)
    worker = threading.Thread(target=sim.advance_to, args=(0.1,))
    worker.start()
    seen_busy = False
    while worker.is_alive():
        try:
            sim.time
        except RuntimeError as e:  # only observable from here while the worker is inside a step
            assert "stepping" in str(e)
            seen_busy = True
    worker.join()
    assert seen_busy
    assert sim.time == pytest.approx(0.1, abs=1e-7)


def test_blow_up_raises_and_keeps_the_last_good_state():
    # A density-error bound far below what the dam break reaches (as tests/cli/blowup.sh).
    sim = rivulet.Simulation("dam_break_2d", overrides=dict(COARSE, **{"solver.name": "wcsph",
                                                                        "solver.blowup_density_error": 0.003}))
    with pytest.raises(rivulet.BlowUpError) as err:
        sim.advance_to(0.3)
    assert isinstance(err.value, RuntimeError) and str(err.value).startswith("the simulation ")
    assert sim.error and sim.error in str(err.value)
    assert np.all(np.isfinite(sim.positions))


def test_parameters_solvers_and_scenes():
    params = rivulet.parameters()
    cli = json.loads(subprocess.run([CLI, "params", "--json"], check=True, capture_output=True, text=True).stdout)
    assert params == cli
    by_path = {p["path"]: p for p in params["parameters"]}
    spacing = by_path["particle_spacing"]
    assert spacing["unit"] == "m" and spacing["min"] == 0 and spacing["min_exclusive"] and spacing["doc"]
    assert by_path["solver.name"]["choices"] == rivulet.solver_names()
    assert {"wcsph", "pcisph", "iisph", "dfsph", "pbf"} <= set(rivulet.solver_names())
    assert rivulet.solver_description("dfsph")
    names = [s["name"] for s in rivulet.scenes()]
    assert "dam_break_2d" in names and all(os.path.exists(s["path"]) for s in rivulet.scenes())
    report = rivulet.Simulation("dam_break_2d", overrides=COARSE).solver_report()
    assert set(report) == {"iterations", "divergence_iterations", "density_error"}
    version = subprocess.run([CLI, "--version"], check=True, capture_output=True, text=True).stdout.split()
    assert version == ["rivulet", rivulet.__version__]
