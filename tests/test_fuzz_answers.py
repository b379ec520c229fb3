"""Hostile inputs to the options that answer questions (``figure --select``, ``figure map
--limit --json``): each is refused with one line naming the option, exit status 2."""

import numpy as np
import pytest
import xarray as xr

from wheelrail.cli import main
from wheelrail.studies import study_checksum

KEY = "track.pad_stiffness"


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    """A synthetic varied study of one depth (fig6) and an unvaried map study."""
    folder = tmp_path_factory.mktemp("fuzz-answers")
    dims = ("flat", "depth", "speed", "position", KEY)
    mx = 150e3 + 1e3 * np.arange(2 * 1 * 3 * 2 * 2, dtype=float).reshape(2, 1, 3, 2, 2)
    ds = xr.Dataset(dict(max_force=(dims, mx), min_force=(dims, mx / 4),
                         loss_of_contact=(dims, np.zeros(mx.shape, bool))),
                    coords={"flat": ["rounded", "new"], "depth": [0.9e-3],
                            "speed": np.array([50.0, 100.0, 150.0]) / 3.6,
                            "position": [0.0, 0.5], KEY: [1e8, 2e8]})
    ds.attrs["study_checksum"] = study_checksum(ds)
    vary = folder / "vary.nc"
    ds.to_netcdf(vary)
    plain = ds.isel({KEY: 0}, drop=True)
    plain = xr.concat([plain, plain.assign(max_force=plain["max_force"] * 1.5)], "depth")
    plain = plain.assign_coords(depth=[0.5e-3, 1.5e-3])
    plain.attrs["study_checksum"] = study_checksum(plain)
    flat = folder / "plain.nc"
    plain.to_netcdf(flat)
    return dict(vary=str(vary), plain=str(flat), out=str(folder / "f.png"))


SELECTS = [
    (f"{KEY}=nan", "not one finite number"),
    (f"{KEY}=inf", "not one finite number"),
    (f"{KEY}=-inf", "not one finite number"),
    (f"{KEY}=", "not one finite number"),
    (f"{KEY}=1e8,2e8", "not one finite number"),
    (f"{KEY}=1e8:2e8:1e8", "not one finite number"),
    (f"{KEY}=0x10", "not one finite number"),
    (f"{KEY}=1e8\n{KEY}=2e8", "not one finite number"),
    (f"{KEY}=１e8", "not one finite number"),               # fullwidth digit: float() takes it
    (f"{KEY}=1_0e7", "not one finite number"),              # float() takes underscores
    (f"{KEY}=1e400", "not one finite number"),
    (f"{KEY}=3e8", "its values: 1e+08, 2e+08"),
    ("=1e8", "give SECTION.FIELD=VALUE"),
    (KEY, "give SECTION.FIELD=VALUE"),
    ("track.rail_mass=60", "does not vary track.rail_mass"),
    ("run.speed=13.9", "does not vary run.speed"),
    ("flat=1", "does not vary flat"),
    ("ünïcode.field=1", "does not vary"),
]


@pytest.mark.parametrize("select, words", SELECTS, ids=[s[0] for s in SELECTS])
def test_hostile_select_values_are_refused_in_one_line(studies, capsys, select, words):
    argv = ["figure", "fig6", "--from", studies["vary"], "--out", studies["out"],
            "--select", select]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err
    assert "Traceback" not in err


def test_select_given_twice_and_on_a_study_that_varies_nothing(studies, capsys):
    cases = [(["figure", "fig6", "--from", studies["vary"], "--select", f"{KEY}=1e8",
               "--select", f"{KEY}=2e8"], "given twice"),
             (["figure", "map", "--from", studies["plain"], "--select", f"{KEY}=1e8"],
              "it varies no model field"),
             (["figure", "fig6", "--speeds", "50", "--select", f"{KEY}=1e8"],
              "a finished study"),
             (["figure", "map", "--from", studies["plain"], "--limit", "nan", "--json"],
              "--limit nan: outside the valid range"),
             (["figure", "map", "--from", studies["plain"], "--limit", "-250", "--json"],
              "--limit -250: outside the valid range")]
    for argv, words in cases:
        assert main(argv + ["--out", studies["out"]]) == 2, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and words in err, (argv, err)


@pytest.mark.parametrize("limit", ["1e-300", "1e30", "0.001"])
def test_extreme_limits_give_a_json_answer_not_an_error(studies, capsys, limit):
    """A limit below every force: exceeded everywhere; above: not reached anywhere."""
    import json

    argv = ["figure", "map", "--from", studies["plain"], "--out", studies["out"], "--limit",
            limit, "--json"]
    assert main(argv) == 0
    f = json.loads(capsys.readouterr().out)["findings"]
    want = "not reached" if float(limit) > 1e6 else "exceeded"
    for flat in ("rounded", "new"):
        assert set(f[flat]["status"]) == {want}
        assert f[flat]["limit_depth_mm"] == [None] * 3
