"""measurement/2 runs: conventions, conversion to the model frame, import, errors.

The convention tests do not invert the loader's formulas: they simulate what a rig's
instruments do (the shaft moving in a machine that turns clockwise or counter-clockwise,
probes at physical angles, a once-per-turn pulse from a keyphasor or from the notch passing
each probe, phase = lag of the signal's positive peak behind the pulse, peak-to-peak
amplitudes) and require the loaded run to equal the model-frame run.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from uqrotor.diagnosis.measurement import (
    MeasurementFileError,
    align_probes,
    check_against_rig,
    check_compatible,
    complex_1x,
    load_run,
    load_runs,
    run_dataset,
    slow_roll_mask,
    to_canonical,
    write_run,
)

SPEEDS = np.linspace(40.0, 400.0, 10)          # rad/s
#: physical probe angles (deg, ccw from +x seen from the drive end) of the file
PHYS_PROBES = [("de_a", 0.0, 45.0, "bearing1"), ("de_b", 0.0, 135.0, "bearing1"),
               ("mid_h", 0.29, 0.0, ""), ("mid_v", 0.29, 90.0, "")]


def _motion(seed=3):
    """Model-frame 1X motion (x, y phasors) at each probe plane and speed."""
    rng = np.random.default_rng(seed)
    n = SPEEDS.size
    xx = (rng.normal(size=(n, 2)) + 1j * rng.normal(size=(n, 2))) * 2e-5
    yy = (rng.normal(size=(n, 2)) + 1j * rng.normal(size=(n, 2))) * 2e-5
    return xx, yy


def _plane(j):
    return 0 if PHYS_PROBES[j][1] == 0.0 else 1


def _instrument(rotation, reference, keyphasor_deg, notch_deg, peak_to_peak):
    """What the rig's instruments report: amplitude and phase lag per probe and speed.

    Model frame: x = Re(Xx e^{i W t}), y = Re(Xy e^{i W t}), rotor mark at model angle W t.
    A clockwise machine is the model mirrored x -> -x (seen from the other end).
    """
    xx, yy = _motion()
    amp = np.empty((SPEEDS.size, len(PHYS_PROBES)))
    phase = np.empty_like(amp)
    n_rad, k_rad = math.radians(notch_deg), math.radians(keyphasor_deg)
    for i, w in enumerate(SPEEDS):
        for j, (_, _, a_deg, _) in enumerate(PHYS_PROBES):
            a = math.radians(a_deg)
            xj, yj = xx[i, _plane(j)], yy[i, _plane(j)]

            def signal(t, xj=xj, yj=yj, a=a, w=w):
                x = np.real(xj * np.exp(1j * w * t))
                y = np.real(yj * np.exp(1j * w * t))
                xp = -x if rotation == "cw" else x          # physical horizontal
                return xp * math.cos(a) + y * math.sin(a)

            # stator angle of the notch at time t: model angle W t + n, mirrored if cw
            target = a if reference == "probe" else k_rad
            if rotation == "cw":        # pi - (W t + n) = target
                wt_pulse = math.pi - target - n_rad
            else:                       # W t + n = target
                wt_pulse = target - n_rad
            t_pulse = wt_pulse / w
            t = t_pulse + np.linspace(0.0, 2 * math.pi / w, 720, endpoint=False)
            s = signal(t)
            th = w * (t - t_pulse)
            c, d = 2 * np.mean(s * np.cos(th)), 2 * np.mean(s * np.sin(th))
            amp[i, j] = math.hypot(c, d) * (2.0 if peak_to_peak else 1.0)
            phase[i, j] = math.degrees(math.atan2(d, c)) % 360.0   # peak at th = phase
    return amp, phase


def _expected():
    """The model-frame run: readings along the model-frame sensing axes."""
    xx, yy = _motion()
    return xx, yy


def _write_import(tmp_path, name, amp, phase, conv, probes=PHYS_PROBES, noise_um=0.5,
                  extra_run="", extra_cols=None):
    rows = ["speed_rpm," + ",".join(f"{p[0]}_amp_um,{p[0]}_phase_deg" for p in probes)
            + ("".join("," + c for c in extra_cols) if extra_cols else "")]
    for i, w in enumerate(SPEEDS):
        cells = [f"{w * 30 / math.pi:.9f}"]
        for j in range(len(probes)):
            cells += [f"{amp[i, j] * 1e6:.9f}", f"{phase[i, j]:.9f}"]
        rows.append(",".join(cells) + ("," * len(extra_cols) if extra_cols else ""))
    (tmp_path / f"{name}.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    lines = ["[run]", f'name = "{name}"', f"noise_1x_um = {noise_um}"]
    lines += [f"{k} = {json.dumps(v)}" for k, v in conv.items()]
    lines.append(extra_run)
    for p in probes:
        lines += ["[[probes]]", f'name = "{p[0]}"', f"position = {p[1]}",
                  f"angle_deg = {p[2]}", f'housing = "{p[3]}"']
    (tmp_path / f"{name}.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return tmp_path / f"{name}.csv"


CASES = [
    ("ccw", "keyphasor", 0.0, 0.0, False),
    ("cw", "keyphasor", 0.0, 0.0, False),
    ("ccw", "keyphasor", 63.0, 20.0, False),
    ("cw", "keyphasor", 250.0, -35.0, True),
    ("ccw", "probe", 0.0, 0.0, False),
    ("cw", "probe", 0.0, 110.0, True),
    ("ccw", "keyphasor", 0.0, 0.0, True),
]


@pytest.mark.parametrize("rotation,reference,key_deg,notch_deg,p2p", CASES)
def test_instrument_conventions_give_the_model_frame_run(tmp_path, rotation, reference,
                                                          key_deg, notch_deg, p2p):
    amp, phase = _instrument(rotation, reference, key_deg, notch_deg, p2p)
    conv = {"rotation": rotation, "phase_reference": reference,
            "keyphasor_angle_deg": key_deg, "notch_angle_deg": notch_deg,
            "amplitude": "peak-to-peak" if p2p else "zero-to-peak"}
    run = load_run(_write_import(tmp_path, "r", amp, phase, conv))
    xx, yy = _expected()
    got = complex_1x(run)
    for j, (name, _, a_deg, _) in enumerate(PHYS_PROBES):
        a_model = math.radians(180.0 - a_deg if rotation == "cw" else a_deg)
        assert run["probe_angle"].values[j] == pytest.approx(a_model % (2 * math.pi),
                                                             abs=1e-12)
        want = xx[:, _plane(j)] * math.cos(a_model) + yy[:, _plane(j)] * math.sin(a_model)
        # CSV holds 1e-9 um and 1e-9 deg: agreement to ~1e-12 m on 2e-5 m readings
        np.testing.assert_allclose(got[:, j], want, atol=1e-12, err_msg=name)
    # the stated noise is peak-to-peak too in a peak-to-peak file
    assert run["noise_1x"].values == pytest.approx(0.5e-6 * (0.5 if p2p else 1.0))
    assert json.loads(run.attrs["converted_from"])["rotation"] == rotation
    assert run.attrs["rotation"] == "ccw" and run.attrs["amplitude"] == "zero-to-peak"


@pytest.mark.parametrize("rotation,reference,key_deg,notch_deg,p2p", CASES[1::2])
def test_netcdf_in_file_conventions_equals_the_import(tmp_path, rotation, reference,
                                                      key_deg, notch_deg, p2p):
    """The same instrument data as a netCDF file in file conventions (units deg, um)."""
    amp, phase = _instrument(rotation, reference, key_deg, notch_deg, p2p)
    conv = {"rotation": rotation, "phase_reference": reference,
            "keyphasor_angle_deg": key_deg, "notch_angle_deg": notch_deg,
            "amplitude": "peak-to-peak" if p2p else "zero-to-peak"}
    ds = xr.Dataset(
        {"amp_1x": (("speed", "probe"), amp * 1e6, {"units": "um"}),
         "phase_1x": (("speed", "probe"), phase, {"units": "deg"})},
        coords={"speed": ("speed", SPEEDS * 30 / math.pi, {"units": "rpm"}),
                "probe": [p[0] for p in PHYS_PROBES],
                "probe_position": ("probe", [p[1] for p in PHYS_PROBES], {"units": "m"}),
                "probe_angle": ("probe", [p[2] for p in PHYS_PROBES], {"units": "deg"}),
                "probe_housing": ("probe", [p[3] for p in PHYS_PROBES])},
        attrs={"uqrotor_schema": "measurement/2", "run": "r", "noise_1x": 0.5e-6, **conv})
    ds.to_netcdf(tmp_path / "r.nc")
    run_nc = load_run(tmp_path / "r.nc")
    run_csv = load_run(_write_import(tmp_path, "r", amp, phase, conv))
    np.testing.assert_allclose(complex_1x(run_nc), complex_1x(run_csv), atol=1e-12)
    np.testing.assert_allclose(run_nc["speed"].values, SPEEDS, rtol=1e-12)


def _canonical_run(**kw):
    rng = np.random.default_rng(7)
    n = SPEEDS.size
    x = (rng.normal(size=(n, 3)) + 1j * rng.normal(size=(n, 3))) * 1e-5
    x[:, 2] = np.nan                                  # a missing probe
    probes = [{"name": "b1_x", "position": 0.0, "angle_deg": 45.0, "housing": "bearing1"},
              {"name": "b1_y", "position": 0.0, "angle_deg": 135.0, "housing": "bearing1"},
              {"name": "disk_x", "position": 0.29, "angle_deg": 0.0}]
    args = dict(noise_1x=[1e-6, 1e-6, 2e-6], dc_gap=rng.normal(size=(n, 3)) * 1e-5,
                noise_dc_gap=2e-6,
                subsync_freq=np.where(SPEEDS > 300, 19.5, np.nan),
                subsync_amp=np.where(SPEEDS[:, None] > 300, 4e-6, np.nan) * np.ones((1, 3)),
                noise_subsync_freq=0.3, onset_speed=310.0, noise_onset_speed=6.0,
                oil_supply_temperature=np.linspace(40, 42, n),
                added_unbalances=[{"mass_radius": 1e-5, "angle_deg": 90.0,
                                   "position": 0.29}], run="trial")
    args.update(kw)
    return run_dataset(SPEEDS, probes, x, **args)


@pytest.mark.parametrize("suffix", ["nc", "csv"])
@pytest.mark.parametrize("conv", [{}, {"rotation": "cw", "keyphasor_angle_deg": 30.0},
                                  {"phase_reference": "probe", "notch_angle_deg": 12.0,
                                   "amplitude": "peak-to-peak", "dc_reading": "gap"}])
def test_write_run_round_trip(tmp_path, suffix, conv):
    run = _canonical_run()
    files = write_run(run, tmp_path / f"r.{suffix}", **conv)
    back = load_run(files[0])
    np.testing.assert_allclose(complex_1x(back), complex_1x(run), atol=1e-12)
    assert np.isnan(back["amp_1x"].values[:, 2]).all()          # missing probe stays NaN
    for key in ("dc_gap", "subsync_amp", "subsync_freq", "oil_supply_temperature",
                "noise_1x", "probe_angle", "probe_position"):
        np.testing.assert_allclose(back[key].values, run[key].values, atol=1e-11, rtol=1e-9,
                                   err_msg=key)
    assert float(back["onset_speed"]) == pytest.approx(310.0, rel=1e-9)
    for key in ("noise_dc_gap", "noise_subsync_freq", "noise_onset_speed", "run",
                "added_unbalances"):
        assert back.attrs[key] == pytest.approx(run.attrs[key]) if isinstance(
            run.attrs[key], float) else back.attrs[key] == run.attrs[key]
    assert back.attrs["slow_roll_max_rpm"] == pytest.approx(run.attrs["slow_roll_max_rpm"])


def test_run_down_is_sorted_and_marked(tmp_path):
    run = _canonical_run()
    down = run_dataset(SPEEDS[::-1], [{"name": "p", "position": 0.0, "angle_deg": 0.0}],
                       complex_1x(run)[::-1, :1], noise_1x=1e-6)
    assert down.attrs["sweep"] == "down"
    np.testing.assert_allclose(down["speed"].values, SPEEDS)
    np.testing.assert_allclose(complex_1x(down)[:, 0], complex_1x(run)[:, 0])
    back = load_run(write_run(down, tmp_path / "d.csv")[0])
    assert back.attrs["sweep"] == "down"
    rows = (tmp_path / "d.csv").read_text().splitlines()
    assert float(rows[1].split(",")[0]) > float(rows[2].split(",")[0])   # written as run


def test_slow_roll_default_and_mask():
    run = _canonical_run()
    assert slow_roll_mask(run).sum() == 3                   # default: lowest three speeds
    run2 = _canonical_run(slow_roll_max_rpm=float(run["speed_rpm"][0]))
    assert slow_roll_mask(run2).sum() == 1
    with pytest.raises(MeasurementFileError, match=r"slow_roll_max_rpm.*lowest speed"):
        _canonical_run(slow_roll_max_rpm=1.0)


# ----------------------------------------------------------------------------- errors

def _good_import(tmp_path, **kw):
    amp, phase = _instrument("ccw", "keyphasor", 0.0, 0.0, False)
    return _write_import(tmp_path, "r", amp, phase, {}, **kw)


def _edit(path, old, new):
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def test_import_errors_name_file_field_value(tmp_path):
    csv_path = _good_import(tmp_path)
    side = csv_path.with_suffix(".toml")
    base_csv, base_toml = csv_path.read_text(), side.read_text()

    def expect(pattern, file=None):
        with pytest.raises(MeasurementFileError, match=pattern) as info:
            load_run(csv_path)
        assert str(file or csv_path.parent) in str(info.value)
        csv_path.write_text(base_csv)
        side.write_text(base_toml)

    _edit(csv_path, "de_a_amp_um", "de_a_amp_in")
    expect(r"column 'de_a_amp_in'.*unit 'in' is not allowed")
    _edit(csv_path, "mid_v_phase_deg", "mid_v_phase_deg,extra_col_m")
    expect(r"column .extra_col_m.*\(probes: de_a")
    _edit(side, 'name = "mid_v"', 'name = "mid_w"')
    expect(r"column 'mid_v_amp_um'")                       # in the CSV, not the TOML
    _edit(side, "[[probes]]", '[[probes]]\nname = "spare"\nposition = 0.0\nangle_deg = 0.0\n'
          '[[probes]]')
    expect(r"column spare_amp.*probe 'spare' of the sidecar has no")
    _edit(side, 'noise_1x_um = 0.5', 'noise_1x_um = 0.5\nrotation = "clockwise"')
    expect(r"\[rotation\] must be one of 'ccw', 'cw', got 'clockwise'")
    _edit(side, 'noise_1x_um = 0.5', 'noise_1x_in = 0.5')
    expect(r"\[run.noise_1x_in\] unit 'in' is not allowed")
    _edit(side, 'noise_1x_um = 0.5', '')
    expect(r"\[noise_1x\] is required")
    _edit(side, 'noise_1x_um = 0.5', 'noise_1x_um = 0.5\ncolour = "red"')
    expect(r"\[run.colour\] is not a \[run\] key")
    rows = base_csv.splitlines()
    csv_path.write_text("\n".join([rows[0], rows[2], rows[1], *rows[3:]]) + "\n")
    expect(r"\[speed\] speeds must be strictly monotonic")
    cells = rows[3].split(",")
    cells[1] = "-" + cells[1]
    csv_path.write_text("\n".join([*rows[:3], ",".join(cells), *rows[4:]]) + "\n")
    expect(r"probe 'de_a': amplitudes must be >= 0, got -")
    cells = rows[3].split(",")
    cells[1] = ""
    csv_path.write_text("\n".join([*rows[:3], ",".join(cells), *rows[4:]]) + "\n")
    expect(r"probe 'de_a' has a phase without an amplitude")
    cells = rows[3].split(",")
    cells[2] = "abc"
    csv_path.write_text("\n".join([*rows[:3], ",".join(cells), *rows[4:]]) + "\n")
    expect(r"column 'de_a_phase_deg'.*data line 3 must be a number or empty \(missing\), got 'abc'")
    csv_path.write_text(base_csv.replace("_amp_um", "_amp_m"))
    expect(r"not a plausible vibration in m")               # um values labelled m
    # dc readings without their noise
    text = base_csv.splitlines()
    csv_path.write_text("\n".join([text[0] + ",de_a_dc_um"] + [r + ",3.0" for r in text[1:]])
                        + "\n")
    expect(r"\[noise_dc_gap\] is required when dc_gap is given")
    _edit(side, "[[probes]]", "[[added_unbalances]]\nmass_radius = 1e-5\nangle_deg = 0.0\n"
          "\n[[probes]]")
    expect(r"\[added_unbalances\[0\].position\] is required")


def test_missing_probe_is_nan(tmp_path):
    amp, phase = _instrument("ccw", "keyphasor", 0.0, 0.0, False)
    amp[:, 1] = np.nan
    phase[:, 1] = np.nan
    csv_path = _write_import(tmp_path, "r", amp, phase, {})
    text = csv_path.read_text().replace("nan", "")
    csv_path.write_text(text)
    run = load_run(csv_path)
    assert np.isnan(run["amp_1x"].values[:, 1]).all()
    assert np.isfinite(run["amp_1x"].values[:, [0, 2, 3]]).all()


def test_file_kind_errors(tmp_path):
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"\x89HDF\r\n\x1a\n\x00\x00\x00binary")
    with pytest.raises(MeasurementFileError, match=r"bin.csv: is a binary file"):
        load_run(binary)
    latin = tmp_path / "latin.toml"
    latin.write_bytes("[run]\nname = 'caf\xe9'\n".encode("latin-1"))
    with pytest.raises(MeasurementFileError, match=r"latin.toml: is not UTF-8 text \(byte 0xe9"):
        load_run(latin)
    fake_nc = tmp_path / "fake.nc"
    fake_nc.write_text("speed_rpm,a\n1,2\n")
    with pytest.raises(MeasurementFileError, match=r"fake.nc: is not a netCDF file"):
        load_run(fake_nc)
    old = tmp_path / "old.toml"
    old.write_text('[measurement]\nkind = "unbalance_response"\n')
    with pytest.raises(MeasurementFileError, match=r"\[measurement\] is a measurement/1 sidecar"):
        load_run(old)
    rig = tmp_path / "rig.toml"
    rig.write_text('[rig]\nname = "x"\n')
    with pytest.raises(MeasurementFileError, match=r"\[rig\] is a rig file, not a run sidecar"):
        load_run(rig)
    with pytest.raises(MeasurementFileError, match=r"run file does not exist"):
        load_run(tmp_path / "nothing.nc")
    with pytest.raises(MeasurementFileError, match=r"suffix '.xlsx' is not a run file"):
        (tmp_path / "a.xlsx").write_text("x")
        load_run(tmp_path / "a.xlsx")
    run = _canonical_run()
    ds = run.copy()
    ds.attrs["uqrotor_schema"] = "measurement/1"
    with pytest.raises(MeasurementFileError, match=r"got 'measurement/1' \(a measurement/1"):
        to_canonical(ds, "x.nc")
    ds = run.copy()
    ds["amp_1x"].attrs["units"] = "furlong"
    with pytest.raises(MeasurementFileError, match=r"\[amp_1x.units\] units 'furlong'"):
        to_canonical(ds, "x.nc")
    ds = run.copy()
    ds.attrs["noise_1x"] = 1e-6
    with pytest.raises(MeasurementFileError, match=r"both as an attribute and as a variable"):
        to_canonical(ds, "x.nc")
    ds = run.drop_vars("phase_1x")
    with pytest.raises(MeasurementFileError, match=r"x.nc: \[phase_1x\] variable is missing"):
        to_canonical(ds, "x.nc")


def test_constructor_errors():
    probes = [{"name": "p", "position": 0.0, "angle_deg": 0.0}]
    x = np.full((SPEEDS.size, 1), 1e-5 + 0j)
    with pytest.raises(MeasurementFileError, match=r"response_1x\] must have shape"):
        run_dataset(SPEEDS, probes, x[:, [0, 0]], noise_1x=1e-6)
    with pytest.raises(MeasurementFileError, match=r"\[noise_1x\] must be > 0 m"):
        run_dataset(SPEEDS, probes, x, noise_1x=0.0)
    with pytest.raises(MeasurementFileError, match=r"probe name 'p' is given twice"):
        run_dataset(SPEEDS, probes * 2, np.hstack([x, x]), noise_1x=1e-6)
    with pytest.raises(MeasurementFileError, match=r"\[noise_onset_speed\] is required"):
        run_dataset(SPEEDS, probes, x, noise_1x=1e-6, onset_speed=200.0)
    run_dataset(SPEEDS, probes, x, noise_1x=1e-6, onset_speed=math.nan)   # none: no noise
    with pytest.raises(MeasurementFileError, match=r"sub-synchronous amplitude.*missing"):
        run_dataset(SPEEDS, probes, x, noise_1x=1e-6, subsync_amp=np.full(x.shape, 1e-6))
    with pytest.raises(MeasurementFileError, match=r"speeds must be strictly monotonic"):
        run_dataset(np.r_[SPEEDS[:3], SPEEDS[1]], probes, x[:4], noise_1x=1e-6)


# ----------------------------------------------------------------------------- several runs

def test_several_runs_compatibility(tmp_path):
    a = _canonical_run()
    b = _canonical_run(run="reference", added_unbalances=[])
    assert len(load_runs([a, b])) == 2
    with pytest.raises(MeasurementFileError, match=r"run name 'trial' is also the name"):
        check_compatible([a, a])
    c = b.assign_coords(probe_angle=("probe", b["probe_angle"].values + [0.1, 0, 0]))
    with pytest.raises(MeasurementFileError, match=r"\[probe_angle\] probe 'b1_x' at"):
        check_compatible([a, c])
    write_run(b, tmp_path / "cw.nc", rotation="cw")
    with pytest.raises(MeasurementFileError, match=r"\[rotation\] rotation 'cw' disagrees"):
        load_runs([a, tmp_path / "cw.nc"])
    d = b.isel(probe=[1, 0])                                    # other order, fewer probes
    al = align_probes([a, d])
    assert [str(p) for p in al[1]["probe"].values] == ["b1_x", "b1_y", "disk_x"]
    np.testing.assert_allclose(complex_1x(al[1])[:, :2], complex_1x(b)[:, :2])
    assert np.isnan(al[1]["amp_1x"].values[:, 2]).all()


def test_check_against_rig():
    rig = {"shaft": {"sections": [{"length": 0.29}, {"length": 0.29}]},
           "bearings": [{"name": "bearing1"}, {"name": "bearing2"}],
           "probes": [{"name": "b1_x", "position": 0.0, "angle_deg": 45.0},
                      {"name": "b1_y", "position": 0.0, "angle_deg": 135.5}]}
    run = _canonical_run()
    added = check_against_rig([run], rig, "rig.toml")
    assert added == [{"name": "disk_x", "position": 0.29, "angle_deg": 0.0}]
    rig["probes"][1]["angle_deg"] = 137.0
    with pytest.raises(MeasurementFileError, match=r"probe 'b1_y' at 135 deg .* rig.toml has 137"):
        check_against_rig([run], rig, "rig.toml")
    rig["probes"][1]["angle_deg"] = 135.0
    rig["bearings"] = [{"name": "de"}]
    with pytest.raises(MeasurementFileError, match=r"housing 'bearing1'.*not a bearing"):
        check_against_rig([run], rig, "rig.toml")
    rig["bearings"] = [{"name": "bearing1"}]
    bad = _canonical_run(added_unbalances=[{"mass_radius": 1e-5, "angle_deg": 0.0,
                                            "position": 0.7}])
    with pytest.raises(MeasurementFileError, match=r"added_unbalances\[0\].position.*outside"):
        check_against_rig([bad], rig, "rig.toml")
