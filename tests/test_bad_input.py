"""Bad input at the command line: a clear message naming the parameter, its value and what is
allowed, the CLI's exit code (2 for bad input), no traceback - and no wrong answer given silently.
Every test runs in-process and fast (no co-simulation)."""

import os
import pathlib
import zipfile

import numpy as np
import pytest

from spindlecosim.orchestrator.cli import main


def write(path, text):
    path.write_text(text)
    return path


def no_traceback(err):
    assert "Traceback" not in err


# -- 1. one unit table ------------------------------------------------------------------------------

def test_one_unit_table_with_hours_and_kinds_used_by_measured_files(tmp_path, capsys):
    from spindlecosim.orchestrator.config.units import UNIT_SUFFIXES, to_si
    from spindlecosim.orchestrator.studies import measured

    assert to_si(2.0, "h") == 7200.0 and UNIT_SUFFIXES["h"].kind == "time"
    assert UNIT_SUFFIXES["degC"].kind == "temperature" and UNIT_SUFFIXES["um"].kind == "length"
    # measured.py has no table of its own: its suffixes, kinds and factors are the configuration's
    for unit, kind in measured.UNIT_KIND.items():
        assert UNIT_SUFFIXES[unit].kind == kind
        assert measured._CONVERSION[unit] == (UNIT_SUFFIXES[unit].factor, UNIT_SUFFIXES[unit].offset)
    meas = write(tmp_path / "m.csv", "time_h,housing_temperature_degC\n0,20\n1,24\n2,26\n")
    sim = write(tmp_path / "s.csv", "time_min,rear_housing_surface_degC\n0,20\n60,24\n120,26\n")
    assert main(["compare", str(meas), "--simulated", str(sim), "--out", str(tmp_path / "o")]) == 0
    assert "RMS error 0 K" in capsys.readouterr().out


# -- 2. compare: simulated columns by name, fig11 files, relative error -------------------------------

FIG11 = ("speed_rpm,thermal_effect,time_min,nose_y_half_pp_um,nose_radial_rms_um,rear_housing_surface_degC\n"
         "1500,0,0.00,1.0,0.7,20.0\n1500,0,10.00,1.1,0.7,22.0\n"
         "1500,1,0.00,1.0,0.7,20.0\n1500,1,10.00,1.3,0.8,22.0\n"
         "2000,1,0.00,2.0,0.7,20.0\n2000,1,10.00,2.3,0.8,23.0\n")


def test_compare_reads_the_fig11_file_of_its_own_help(tmp_path, capsys):
    fig11 = write(tmp_path / "fig11_radial_response.csv", FIG11)
    meas = write(tmp_path / "m.csv", "time_min,radial_response_um\n0,1.0\n5,1.15\n10,1.3\n")
    assert main(["compare", str(meas), "--simulated", str(fig11), "--speed", "1500", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "column 'nose_y_half_pp_um'" in out and "speed_rpm = 1500, thermal_effect = 1" in out
    assert "3 of 3 points compared" in out and "(of |measured|)" in out
    # several speeds and no --speed: say which are there
    assert main(["compare", str(meas), "--simulated", str(fig11), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "several speeds (1500, 2000 rpm); choose one with --speed" in err
    no_traceback(err)
    assert main(["compare", str(meas), "--simulated", str(fig11), "--speed", "1700", "--out", str(tmp_path / "o")]) == 2
    assert "--speed 1700 rpm is not in column 'speed_rpm'; allowed: 1500, 2000" in capsys.readouterr().err


def test_compare_takes_the_rear_housing_by_name_says_so_and_relates_error_to_the_measured_range(tmp_path, capsys):
    # like results/warmup.csv: the shaft front end is the second column, the housing further right
    sim = write(tmp_path / "warmup.csv", "time_min,shaft_front_end_degC,rear.housing_degC,rear_housing_surface_degC\n"
                                         "0,20,20,20\n60,40,29,28\n120,50,34,33\n")
    meas = write(tmp_path / "m.csv", "time_min,housing_temperature_degC\n0,21\n60,29\n120,34\n")
    assert main(["compare", str(meas), "--simulated", str(sim), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "simulated: column 'rear_housing_surface_degC'" in out
    # |error| = 1, 1, 1 K over a measured range of 13 K: 7.69 %, not 1 K / 300 K
    assert "mean relative error 7.69 % (of the measured range 13 K)" in out
    assert main(["compare", str(meas), "--simulated", str(sim), "--column", "rear.housing_degC",
                 "--out", str(tmp_path / "o")]) == 0
    captured = capsys.readouterr()
    assert "simulated: column 'rear.housing_degC'" in captured.out
    assert "shaft_front_end" not in captured.out + captured.err
    assert main(["compare", str(meas), "--simulated", str(sim), "--column", "nose_um", "--out", str(tmp_path / "o")]) == 2
    assert "--column 'nose_um' is not in the file" in capsys.readouterr().err


# -- 3. show on bad result files ----------------------------------------------------------------------

def good_result(path):
    from spindlecosim.orchestrator.cosim.results import RunResult

    t = np.linspace(0.0, 0.01, 5)
    vals = np.column_stack([np.sin(t), np.cos(t)])
    return RunResult(["spindle.nose.y", "spindle.nose.z"], t, vals, t[:2], vals[:2],
                     {"spindle.nose.y": "m", "spindle.nose.z": "m"},
                     {"status": "completed", "versions": {}}).save(path)


@pytest.mark.parametrize("case", ["truncated", "empty", "random", "foreign", "corrupted"])
def test_show_refuses_bad_result_files_without_traceback(tmp_path, capsys, case):
    path = tmp_path / "run.npz"
    if case == "truncated":
        good = good_result(tmp_path / "good.npz").read_bytes()
        path.write_bytes(good[: len(good) // 2])
    elif case == "empty":
        path.write_bytes(b"")
    elif case == "random":
        path.write_bytes(np.random.default_rng(1).bytes(4000))
    elif case == "foreign":
        np.savez(path, a=np.arange(3))
    else:  # a zip whose member is garbage
        with zipfile.ZipFile(path, "w") as z:
            z.writestr("names.npy", b"not an array")
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"result file {str(path)!r}" in err
    assert "allow_pickle" not in err
    no_traceback(err)


def test_show_checks_variable_names_before_writing_a_figure(tmp_path, capsys):
    path = good_result(tmp_path / "run.npz")
    plots = tmp_path / "plots"
    assert main(["show", str(path), "--plot", str(plots), "--variables", "spindle.nose.y", "spindle.nose.q"]) == 2
    err = capsys.readouterr().err
    assert "--variables spindle.nose.q: not in" in err and "allowed: spindle.nose.y, spindle.nose.z" in err
    no_traceback(err)
    assert not plots.exists()


# -- 4. option ranges -----------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, message", [
    (["characteristics", "--speed-step", "0"], "--speed-step = 0 is out of range: allowed (0, 30000] rpm"),
    (["characteristics", "--max-speed", "-5"], "--max-speed = -5 is out of range: allowed [0, 30000] rpm"),
    (["characteristics", "--preloads", "100", "-1"], "--preloads = -1 is out of range: allowed [0, 5000] N"),
    (["modes", "--count", "0"], "--count = 0 is out of range: allowed [1, "),
    (["modes", "--speeds", "-100"], "--speeds = -100 is out of range: allowed [0, 30000] rpm"),
])
def test_out_of_range_options_are_refused(tmp_path, capsys, argv, message):
    assert main(argv + ["--out", str(tmp_path / "out")]) == 2
    captured = capsys.readouterr()
    assert message in captured.err
    no_traceback(captured.err)
    assert "rpm:" not in captured.out  # modes: no empty table printed
    assert not (tmp_path / "out").exists()


def test_characteristics_speeds_are_whole_steps(tmp_path, monkeypatch, capsys):
    seen = {}

    def capture(cfg, speeds_rpm, **k):
        seen["speeds"] = speeds_rpm
        raise RuntimeError("stop here")

    monkeypatch.setattr("spindlecosim.orchestrator.studies.characteristics.bearing_characteristics", capture)
    assert main(["characteristics", "--max-speed", "0.3", "--speed-step", "0.1", "--out", str(tmp_path)]) == 1
    assert seen["speeds"] == (0.0, 0.1, 0.2, 0.3)  # np.arange gave 0.30000000000000004


# -- 5. output folders ------------------------------------------------------------------------------------

@pytest.fixture
def read_only(tmp_path, monkeypatch):
    """A folder nothing can be created in (simulated, so that the test also holds when run as root)."""
    ro = tmp_path / "ro"
    ro.mkdir()
    real_mkdir, real_mkstemp = pathlib.Path.mkdir, __import__("tempfile").mkstemp

    def mkdir(self, *a, **k):
        if ro in self.parents or self == ro:
            raise PermissionError(13, "Permission denied", str(self))
        return real_mkdir(self, *a, **k)

    def mkstemp(*a, dir=None, **k):
        if dir is not None and (pathlib.Path(dir) == ro or ro in pathlib.Path(dir).parents):
            raise PermissionError(13, "Permission denied", str(dir))
        return real_mkstemp(*a, dir=dir, **k)

    monkeypatch.setattr(pathlib.Path, "mkdir", mkdir)
    monkeypatch.setattr("tempfile.mkstemp", mkstemp)
    return ro


@pytest.mark.parametrize("command", ["build", "run"])
def test_read_only_output_folder_is_a_clear_error_before_any_work(read_only, monkeypatch, capsys, command):
    def must_not_run(*a, **k):
        raise AssertionError("started although the output folder cannot be written")

    monkeypatch.setattr("spindlecosim.fmus.build.build_fmus", must_not_run)
    monkeypatch.setattr("spindlecosim.orchestrator.cosim.runner.run_coupled", must_not_run)
    out = read_only / "out"
    assert main([command, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--out {str(out)!r}: cannot write there (Permission denied)" in err
    no_traceback(err)


def test_failed_run_removes_the_folders_it_created(tmp_path, monkeypatch, capsys):
    def diverge(*a, **k):
        raise RuntimeError("co-simulation diverged at t = 0.01 s")

    monkeypatch.setattr("spindlecosim.orchestrator.cosim.runner.run_coupled", diverge)
    out = tmp_path / "new" / "results"
    assert main(["run", "--out", str(out)]) == 1
    assert "diverged" in capsys.readouterr().err
    assert not (tmp_path / "new").exists()
    kept = tmp_path / "kept"
    kept.mkdir()
    assert main(["run", "--out", str(kept)]) == 1
    assert kept.is_dir()  # a folder that was there before stays


def test_oserror_in_a_command_is_a_message_not_a_traceback(tmp_path, monkeypatch, capsys):
    def full(*a, **k):
        raise OSError(28, "No space left on device", str(tmp_path / "x.fmu"))

    monkeypatch.setattr("spindlecosim.fmus.build.build_fmus", full)
    assert main(["build", "--out", str(tmp_path / "fmus")]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and "x.fmu" in err
    no_traceback(err)


# -- 6. file modes ------------------------------------------------------------------------------------------

def test_atomically_written_files_respect_the_umask(tmp_path, capsys):
    old = os.umask(0o022)
    try:
        assert main(["warmup", "--hours", "0.1", "--dt", "60", "--out", str(tmp_path)]) == 0
    finally:
        os.umask(old)
    assert (tmp_path / "warmup.csv").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "warmup.png").stat().st_mode & 0o777 == 0o644


# -- 7. Python API defaults match the configuration -------------------------------------------------------

def test_centrifugal_softening_defaults_to_off_as_in_the_configuration():
    import inspect

    from spindlecosim.models.rotor import Rotor
    from spindlecosim.models.spindle import SpindleParameters
    from spindlecosim.orchestrator.config import load_config

    assert load_config().spindle.centrifugal_softening is False
    assert inspect.signature(Rotor).parameters["centrifugal_softening"].default is False
    assert SpindleParameters.__dataclass_fields__["centrifugal_softening"].default is False
    rotor = Rotor(load_config().spindle.elements)
    assert not rotor.Mc.any()


# -- 8. sweeps: grid values checked up front and free of float noise ---------------------------------------

@pytest.mark.parametrize("argv, message", [
    (["--axis", "speed", "--start", "-1000", "--stop", "2000", "--points", "4"],
     "sweep speed_rpm = -1000.0 is out of range: allowed [0, 30000] (operating.speed_rpm)"),
    (["--axis", "eccentricity", "--start", "1", "--stop", "1e6", "--points", "2"],
     "sweep eccentricity_um = 1000000.0 is out of range: allowed [0, 1000] (operating.eccentricity_um)"),
    (["--axis", "preload", "--start", "-1", "--stop", "100", "--points", "2"],
     "sweep preload_N = -1.0 is out of range: allowed [0, 5000] (operating.preload_N)"),
    (["--points", "0"], "--points = 0 is out of range: allowed [1, 100000] values"),
])
def test_sweep_grid_is_checked_before_any_point_runs(tmp_path, monkeypatch, capsys, argv, message):
    def must_not_run(*a, **k):
        raise AssertionError("the sweep started")

    monkeypatch.setattr("spindlecosim.orchestrator.cosim.runner.ensure_fmus", must_not_run)
    monkeypatch.setattr("spindlecosim.orchestrator.sweeps.run_sweep", must_not_run)
    assert main(["sweep", *argv, "--out", str(tmp_path / "sweep"), "--fmus", str(tmp_path / "fmus")]) == 2
    err = capsys.readouterr().err
    assert message in err
    no_traceback(err)
    assert not (tmp_path / "sweep").exists()


def test_sweep_grid_values_carry_no_float_noise():
    from spindlecosim.orchestrator.config import load_config
    from spindlecosim.orchestrator.studies.bifurcation import sweep_points
    from spindlecosim.orchestrator.sweeps import grid

    assert grid(speed_rpm=[1999.9999999999998, 0.30000000000000004]) == [{"speed_rpm": 2000.0}, {"speed_rpm": 0.3}]
    cfg = load_config(None, {"operating": {"speed_rpm": 2000.0}})  # 2000 rpm -> rad/s -> rpm
    points = sweep_points(cfg, "preload", np.linspace(100.0, 1000.0, 31), (False,))
    assert {p["speed_rpm"] for p in points} == {2000.0}
    assert [p["preload_N"] for p in points][:4] == [100.0, 130.0, 160.0, 190.0]
