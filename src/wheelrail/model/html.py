"""HTML tables for Jupyter: a model's parameters and a result's key figures (a leaf module).

Jupyter shows an object by its ``_repr_html_``: :class:`wheelrail.Model` draws its parameters
with :func:`model_table` (each field with its symbol, value, unit and valid range, read from
the field metadata of :func:`wheelrail.model.validation.param`), and the result accessor
``ds.wheelrail`` draws a result's or a study's summary with :func:`figures_table`.  Only the
standard library's :func:`html.escape` is used; every text is escaped.
"""

from __future__ import annotations

import dataclasses
import enum
import html
import numbers

from .validation import range_text

__all__ = ["table", "model_table", "figures_table", "format_value", "SUFFIX_UNITS"]

#: the unit of a summary key by its suffix (``max_force_kN`` -> kN), longest suffix first
SUFFIX_UNITS = (("_kNm", "kN m"), ("_kN", "kN"), ("_MPa", "MPa"), ("_mm2", "mm2"),
                ("_kmh", "km/h"), ("_s", "s"), ("_m", "m"), ("_factor", "-"))

_STYLE = ("<style>.wheelrail-table td, .wheelrail-table th {text-align: left; "
          "padding: 0.1em 0.6em;} .wheelrail-table td.num {text-align: right; "
          "font-family: monospace;}</style>")


def format_value(value) -> str:
    """A value as the tables show it: numbers to 6 significant digits, enums by their value.

    Parameters
    ----------
    value : object
        A field's or a summary's value.
    """
    if isinstance(value, enum.Enum):
        return str(value.value)
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return f"{float(value):.6g}"
    return str(value)


def table(header, rows, caption: str = "") -> str:
    """An HTML table, every cell escaped.

    Parameters
    ----------
    header : sequence of str
        Column titles.
    rows : sequence of sequence of object
        One sequence of cells per row, as long as ``header``; a number is right-aligned.
    caption : str
        Shown above the table.
    """
    out = [_STYLE, '<table class="wheelrail-table">']
    if caption:
        out.append(f"<caption>{html.escape(caption)}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
               + "</tr></thead><tbody>")
    for row in rows:
        cells = []
        for cell in row:
            num = isinstance(cell, numbers.Real) and not isinstance(cell, bool)
            text = html.escape(format_value(cell))
            cells.append(f'<td class="num">{text}</td>' if num else f"<td>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def model_table(model, sections=("wheel", "track", "contact", "flat", "run")) -> str:
    """The parameters of a model as one HTML table: section, field, symbol, value, unit and
    valid range (SI), from each field's metadata; choices (enums) show their value and the
    values they take; the irregularities, when there are any, follow as a row each.

    Parameters
    ----------
    model : Model
    sections : sequence of str
        The dataclass sections of the model to show, in order.
    """
    rows = []
    for name in sections:
        section = getattr(model, name)
        for f in dataclasses.fields(section):
            value = getattr(section, f.name)
            md = f.metadata
            if "unit" in md:
                rows.append((name, f.name, md["symbol"], value, md["unit"], range_text(md),
                             md["doc"]))
            elif isinstance(value, enum.Enum):
                choices = ", ".join(str(k.value) for k in type(value))
                rows.append((name, f.name, "", value, "-", f"one of {choices}",
                             f"a choice ({type(value).__name__})"))
            else:
                rows.append((name, f.name, "", value, "-", "", ""))
    irr = getattr(model, "irregularities", None)
    if irr is not None and not irr.is_empty:
        for key, value in irr.to_dict().items():
            rows.append(("irregularities", key, "", str(value), "SI", "", ""))
    return table(("section", "field", "symbol", "value", "unit", "valid range", "meaning"),
                 rows, caption=f"wheelrail {type(model).__name__} (SI units)")


def _unit_of(key: str) -> str:
    for suffix, unit in SUFFIX_UNITS:
        if key.endswith(suffix):
            return unit
    return "-"


def figures_table(figures: dict, caption: str) -> str:
    """Key figures (a summary dict whose keys end in their unit, ``max_force_kN``) as an HTML
    table of quantity, value and unit.

    Parameters
    ----------
    figures : dict
        {key: value}; the unit is read from the key's suffix (:data:`SUFFIX_UNITS`).
    caption : str
        Shown above the table (e.g. the peak force).
    """
    rows = [(key, value, _unit_of(key)) for key, value in figures.items()]
    return table(("quantity", "value", "unit"), rows, caption=caption)
