"""HTML in Jupyter: a model's parameters and a result's or a study's summary as tables.

The tables are read back with the standard library's HTML parser, and every number in them is
compared with the object it shows: the fields and their metadata, the result's force history,
the study's grid.
"""

import dataclasses
from html.parser import HTMLParser

import numpy as np
import pytest

import wheelrail as wr
from wheelrail.model.validation import range_text


class _Cells(HTMLParser):
    """The caption and the rows of cells of an HTML table."""

    def __init__(self):
        super().__init__()
        self.rows, self.caption, self._row, self._cell, self._in_caption = [], "", None, None, False

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = ""
        elif tag == "caption":
            self._in_caption = True

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._row.append(self._cell)
            self._cell = None
        elif tag == "tr":
            self.rows.append(self._row)
        elif tag == "caption":
            self._in_caption = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
        elif self._in_caption:
            self.caption += data


def _parse(text):
    p = _Cells()
    p.feed(text)
    return p


def test_model_html_is_a_table_of_every_field_with_its_unit_and_range():
    model = wr.Model().replace(speed=150 / 3.6, depth=1.2e-3, length=0.12)
    text = model._repr_html_()
    assert "<table" in text
    p = _parse(text)
    header, *rows = p.rows
    assert header == ["section", "field", "symbol", "value", "unit", "valid range", "meaning"]
    by_key = {(r[0], r[1]): r for r in rows}
    n = 0
    for section in ("wheel", "track", "contact", "flat", "run"):
        obj = getattr(model, section)
        for f in dataclasses.fields(obj):
            row = by_key[(section, f.name)]
            value = getattr(obj, f.name)
            md = f.metadata
            if "unit" in md:
                assert row[4] == md["unit"], (section, f.name)
                assert row[5] == range_text(md)
                assert row[2] == md["symbol"]
                assert float(row[3]) == pytest.approx(value, rel=1e-6), (section, f.name)
            else:                                        # a choice: its value and the others
                assert row[3] == value.value and all(k.value in row[5] for k in type(value))
            n += 1
    assert len(rows) == n                                # nothing else, nothing twice
    assert by_key[("run", "speed")][3] == "41.6667"      # the changed values, not the defaults
    assert by_key[("flat", "depth")][3] == "0.0012"


def test_model_html_escapes_text_and_lists_irregularities():
    from wheelrail.model.irregularities import Irregularities, RailJoint

    irr = Irregularities(rail_joints=[RailJoint(position=1.0, length=0.5, depth=1e-3)])
    text = wr.Model().replace(kind="none", irregularities=irr)._repr_html_()
    rows = _parse(text).rows
    (joint,) = [r for r in rows if r[0] == "irregularities"]
    assert joint[1] == "rail_joints" and "0.5" in joint[3]
    assert "<td>rho I</td>" in text and "<td>m&#x27;</td>" in text   # symbols, escaped
    assert "'" not in text                                        # every quote escaped


def test_result_html_gives_the_peak_in_kN_and_the_dataset_repr_stays_xarrays():
    model = wr.Model().replace(mapping="paper")
    ds = wr.simulate(model)
    text = ds.wheelrail._repr_html_()
    p = _parse(text)
    peak_kN = float(ds["contact_force"].max()) / 1e3
    values = {r[0]: r[1] for r in p.rows[1:]}
    assert float(values["max_force_kN"]) == pytest.approx(peak_kN, rel=5e-6)
    assert f"peak {peak_kN:.6g} kN" in p.caption
    x_peak = float(ds["x"].values[int(np.argmax(ds["contact_force"].values))])
    assert float(values["x_max_force_m"]) == pytest.approx(x_peak, rel=5e-6)
    assert float(values["min_force_kN"]) == pytest.approx(float(ds.contact_force.min()) / 1e3,
                                                          rel=5e-6)
    # every row has its unit from its key
    units = {r[0]: r[2] for r in p.rows[1:]}
    assert units["max_force_kN"] == "kN" and units["speed_kmh"] == "km/h"
    assert units["x_max_force_m"] == "m" and units["wall_time_s"] == "s"
    assert "wheelrail-table" not in ds._repr_html_()       # xarray's own repr is untouched


def test_study_html_gives_the_highest_peak_of_the_grid_and_where():
    model = wr.Model().replace(mapping="paper")
    ds = wr.sweep(model, speeds=[50 / 3.6, 150 / 3.6], positions=2, flats=("new", "rounded"),
                  workers=1, progress=False)
    p = _parse(ds.wheelrail._repr_html_())
    values = {r[0]: r[1] for r in p.rows[1:]}
    peak = ds["max_force"]
    assert float(values["max_force_kN"]) == pytest.approx(float(peak.max()) / 1e3, rel=5e-6)
    assert float(values["min_force_kN"]) == pytest.approx(float(ds.min_force.min()) / 1e3, rel=5e-6)
    assert int(values["n_runs"]) == 8
    assert int(values["runs_with_loss_of_contact"]) == int(ds.loss_of_contact.sum())
    where = peak.where(peak == peak.max(), drop=True)
    flat, speed = str(where.flat.values[0]), float(where.speed.values[0]) * 3.6
    assert f"flat = {flat}" in p.caption and f"speed_kmh = {speed:.9g}" in p.caption
    assert f"peak {float(peak.max()) / 1e3:.6g} kN" in p.caption
    assert np.isclose(float(where.position.values[0]),
                      float(p.caption.split("position = ")[1].split(")")[0].split(",")[0]))
