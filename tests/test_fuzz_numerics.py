"""Hostile inputs to the solvers' size and accuracy checks: each exits with status 2 and one line, before
any heavy work (no Green's functions, no roughness realised, no file read whole)."""


import pytest

from wheelrail.cli import main

CASES = {
    # item 9: the half-space's cost per step (0.5 mm elements over 60 m: took 580 s)
    "halfspace-0.5mm-60m": (["run", "--contact", "halfspace", "--set",
                             "contact.element_size=0.0005", "--distance", "60"],
                            "Contact.element_size"),
    # item 9: a 1 um rail defect (a table at 31 nm: took 355 s and 3.15 GB)
    "defect-1um": (["run", "--flat", "none", "--rail-defect", "x=0.1,length=1e-6,height=-1e-5",
                    "--max-time", "10", "--max-memory", "1"], "roughness table"),
    # item 4: an endless roughness file
    "dev-zero": (["run", "--flat", "none", "--rail-roughness", "/dev/zero"], "MiB"),
    # item 4: every spring's force over 100 m, written to NetCDF (1.37 GiB of forces; the
    # write's buffers come on top while the result is in memory)
    "springs-100m": (["run", "--springs", "--out", "{tmp}/f.nc", "--distance", "100",
                      "--max-memory", "1.6"], "--springs"),
    "springs-run-out": (["run", "--springs", "--out", "{tmp}/f.nc", "--set", "run.run_out=98",
                         "--max-memory", "1.6"], "--max-memory"),
    # item 11: a lightly damped track too short for its damping (fast against direct +0.66 %)
    "light-track-70-bays": (["verify", "--flat", "none", "--speed", "138", "--start", "static",
                             "--set", "track.pad_damping=5e3"], "Track.n_bays = 70"),
    # item 4: a roughness file larger than the limit (sparse: no disk used)
    "big-file": (["run", "--flat", "none", "--rail-roughness", "{tmp}/big.csv"], "MiB"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_numerics_input(name, tmp_path, capsys, no_heavy_work):
    argv, needle = CASES[name]
    with open(tmp_path / "big.csv", "wb") as fh:
        fh.truncate(100 * 2 ** 20)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code = main(argv)                     # refused before the work (no_heavy_work)
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert needle in err, err


def test_out_of_memory_is_one_line(monkeypatch, capsys):
    """A MemoryError that the estimate did not foresee ends in one line, not a traceback."""
    import wheelrail.solvers.fast

    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(wheelrail.solvers.fast, "simulate", no_memory)
    assert main(["run", "--flat", "none"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "out of memory" in err and "--max-memory" in err, err
