"""The Model the options describe, the same way for every command.

:func:`model_from_args` turns the parsed options into a :class:`~wheelrail.model.parameters.Model`
(:func:`build_model`): the defaults, then the ``--config`` file (a table), then the options as
overrides of single fields in SI (:func:`wheelrail.cli.overrides.overrides_from_args`), merged
and validated once (:meth:`~wheelrail.model.parameters.Model.from_layers`); errors about a
field an option set are restated in the option's terms
(:func:`wheelrail.cli.overrides.restate`).  Then, unless the user chose them, the run-in, the
contact window and the run-out follow the library's run plan (:mod:`wheelrail.plan.policy`:
:func:`~wheelrail.plan.policy.fit_run_in`, :func:`~wheelrail.plan.policy.choose_window`,
:func:`~wheelrail.plan.policy.cover_run`), with notes on stderr; options that would have no
effect are errors.  Heavy modules are imported inside the functions, so that ``--help`` stays
fast.
"""

from __future__ import annotations

import math
import sys

from ..errors import ConfigError, ParameterError, WheelrailError
from ..model.units import KMH, MM
from .overrides import Origin, overrides_from_args, restate
from .values import typed_text

__all__ = ["build_model", "model_from_args", "study_model_options", "check_study_options"]


def _section(data, name) -> dict:
    sec = data.get(name, {})
    return sec if isinstance(sec, dict) else {}


def _irregularity_overrides(args, merged):
    """The roughness and irregularity options as overrides of whole ``irregularities``
    fields (the file's items followed by the command line's), and whether any extra flat of
    the command line took the main flat's depth and length."""
    from ..model.flats import Flat, FlatKind
    from ..model.irregularities import (SpectrumRoughness, defect_from_text, extra_flat_from_text,
                                  harmonic_from_text, joint_from_text, source_from_text)

    irr = _section(merged, "irregularities")
    over = {}

    def items(name):
        found = irr.get(name, [])
        if not isinstance(found, list):        # --set irregularities.NAME.FIELD=... made a table
            option = {"rail_roughness": "--rail-roughness spectrum:iso3095,level_offset=-5",
                      "wheel_roughness": "--wheel-roughness spectrum:NAME,level_offset=-5"
                      }.get(name, f"--{name.replace('_', '-').rstrip('s')} ...")
            raise ParameterError(f"irregularities.{name} is a list of items, so --set "
                                 f"irregularities.{name}.FIELD cannot set a field of one; give "
                                 f"the field with the item ({option}) or in a "
                                 f"[[irregularities.{name}]] table of --config")
        return list(found)

    seed = getattr(args, "seed", None) or 0
    if not 0 <= seed < 2 ** 63:
        raise ParameterError(f"--seed {seed}: outside the valid range [0, {2 ** 63 - 1}]")
    k = 0
    units = getattr(args, "roughness_units", None)
    files = 0
    for name in ("rail_roughness", "wheel_roughness"):
        texts = getattr(args, name, None) or []
        if texts:
            new = []
            for text in texts:
                src = source_from_text(text, seed=seed + k, units=units or "m")
                files += hasattr(src, "path")
                k += isinstance(src, SpectrumRoughness)
                new.append(src.to_dict())
            over[f"irregularities.{name}"] = items(name) + new
    if units is not None and files == 0:
        raise ParameterError(f"--roughness-units {units}: no roughness file on the command line "
                             f"uses it (--rail-roughness or --wheel-roughness FILE.csv; a file "
                             f"in --config has its own units key)")
    if getattr(args, "seed", None) is not None and k == 0:
        raise ParameterError(f"--seed {args.seed}: no spectrum:NAME source on the command line "
                             f"uses it (--rail-roughness or --wheel-roughness spectrum:NAME; a "
                             f"spectrum in --config has its own seed)")
    for name, option, parse in (("rail_joints", "rail_joint", joint_from_text),
                                ("rail_defects", "rail_defect", defect_from_text)):
        texts = getattr(args, option, None) or []
        if texts:
            over[f"irregularities.{name}"] = items(name) + [parse(t).to_dict() for t in texts]
    took = {"depth": False, "length": False}
    texts = getattr(args, "extra_flat", None) or []
    if texts:
        try:
            main = Flat(**_section(merged, "flat"))
        except (WheelrailError, TypeError):
            main = None      # the model's validation reports it
        new = []
        for text in texts:
            ef = extra_flat_from_text(text, default=main)
            keys = {item.partition("=")[0].strip() for item in text.split(",")}
            if main is not None and main.kind is not FlatKind.NONE:
                took["depth"] |= "depth" not in keys
                took["length"] |= "length" not in keys and ef.kind is FlatKind.ROUNDED
            new.append(ef.to_dict())
        over["irregularities.extra_flats"] = items("extra_flats") + new
    texts = getattr(args, "out_of_roundness", None) or []
    if texts:
        oor = irr.get("out_of_roundness")
        oor = dict(oor) if isinstance(oor, dict) else {}
        harmonics = list(oor.get("harmonics", []))
        path = oor.get("path", "")
        for t in texts:
            if t.strip().lower().endswith(".csv"):
                if path:
                    raise ParameterError(f"--out-of-roundness {t!r}: only one out-of-roundness file "
                                         f"can be given (already {path!r})")
                path = t.strip()
            else:
                harmonics.append(list(harmonic_from_text(t)))
        oor.update(harmonics=harmonics, path=path)
        over["irregularities.out_of_roundness"] = oor
    return over, took


def _check_no_ops(args, model, took, origins=None) -> None:
    """Options that would have no effect on ``model`` are errors (exit status 2)."""
    from ..model.flats import FlatKind, new_flat_length

    kind = model.flat.kind
    length = getattr(args, "length", None)
    if length is not None and kind is not FlatKind.ROUNDED and not took["length"]:
        if kind is FlatKind.NEW:
            l0 = new_flat_length(model.flat.depth, model.wheel.radius)
            why = (f"a new flat's length follows from its depth ({l0 / MM:.4g} mm for "
                   f"{model.flat.depth / MM:g} mm)")
        else:
            why = "a round wheel (--flat none) has no flat"
        raise ParameterError(f"--length {typed_text(length)}: {why}; --length is the true length of "
                             f"a rounded flat (--flat rounded)")
    depth = getattr(args, "depth", None)
    if depth is not None and kind is FlatKind.NONE and not took["depth"]:
        raise ParameterError(f"--depth {typed_text(depth)}: a round wheel (--flat none) has no flat; "
                             f"give --flat new or rounded")
    _check_set_no_ops(model, origins or {})


def _check_set_no_ops(model, origins) -> None:
    """A ``--set`` of a field that ``model`` does not use is an error, as ``--length`` is: the
    length of a flat that is not rounded, the depth of a round wheel, the contact window
    and grid of a contact model without them."""
    from ..contact.registry import CONTACT_LAWS
    from ..model.flats import FlatKind

    # the contact fields each contact model uses; a --set of another has no effect
    uses = {m.value: law.fields for m, law in CONTACT_LAWS.items()}
    kind = model.flat.kind
    for key, origin in origins.items():
        if origin.option != "--set":
            continue
        why = None
        if key == "flat.length" and kind is not FlatKind.ROUNDED:
            why = ("a new flat's length follows from its depth" if kind is FlatKind.NEW
                   else "a round wheel has no flat")
            why += "; flat.length is the true length of a rounded flat (flat.kind = rounded)"
        elif key == "flat.depth" and kind is FlatKind.NONE:
            why = "a round wheel (flat.kind = none) has no flat; give flat.kind new or rounded"
        elif key.startswith("contact.") and key.split(".")[1] in set().union(*uses.values()):
            contact = model.contact.model.value
            if key.split(".")[1] not in uses[contact]:
                users = sorted(m for m, used in uses.items() if key.split(".")[1] in used)
                why = (f"the contact model {contact!r} does not use it (it belongs to "
                       f"{' and '.join(users)}; --contact chooses the model)")
        if why:
            raise ParameterError(f"{origin.text()}: would have no effect: {why}")


def _config_speed_note(args, config, over) -> list:
    """The note that says in km/h the speed a config file gives as a bare whole number (SI:
    m/s, where the command line speaks km/h: ``speed = 50`` is 180 km/h; a file written by
    ``wheelrail config`` holds 13.88888888888889, which needs no note)."""
    speed = _section(config, "run").get("speed")
    if ("run.speed" in over or hasattr(args, "speeds") or isinstance(speed, bool)
            or not isinstance(speed, (int, float)) or not float(speed).is_integer()):
        return []                     # set by an option or a study's grid, or not typed whole
    return [f"--config {args.config}: [run] speed = {speed:g} is in m/s (the file is SI): "
            f"{speed / KMH:.4g} km/h; write speed = \"{speed:g} km/h\" if km/h was meant"]


def _rounded_length(args, merged, config, over, origins):
    """The length of a rounded flat from ``--length-ratio``, or from the paper's ratio 1.76
    when only its depth was given (``--depth 1.2``: the paper's 0.9 mm x 100 mm flat scaled,
    not 100 mm whatever the depth); ``over`` gets it, and the note that says so (None
    otherwise: a length given, a depth not given or the default one, a flat not rounded)."""
    from ..model.flats import Flat, PAPER_LENGTH_RATIO, new_flat_length
    from ..model.parameters import Wheel

    if hasattr(args, "speeds"):
        return None                   # a study: its --length and --length-ratio are its own
    flat, wheel = _section(merged, "flat"), _section(merged, "wheel")
    default = Flat()
    depth = flat.get("depth", default.depth)
    radius = wheel.get("radius", Wheel.__dataclass_fields__["radius"].default)
    ratio = getattr(args, "length_ratio", None)
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < math.inf
           for v in (depth, radius)) or not depth < radius / 2:
        return None                   # the validation says what is wrong with them
    if ratio is not None:
        if flat.get("kind", default.kind.value) != "rounded":
            raise ParameterError(f"--length-ratio {typed_text(ratio)}: the flat is not rounded; "
                                 f"--length-ratio sets the length of a rounded flat, a new "
                                 f"flat's length follows from its depth")
        if "flat.length" in over:
            raise ParameterError(f"{origins['flat.length'].text()} and --length-ratio "
                                 f"{typed_text(ratio)} both set flat.length; give one")
        if not (math.isfinite(ratio) and ratio > 0):
            raise ParameterError(f"--length-ratio {typed_text(ratio)}: outside the valid range "
                                 f"(1, inf)")
        l0 = new_flat_length(depth, radius)
        over["flat.length"] = float(ratio) * l0
        origins["flat.length"] = Origin("--length-ratio", typed_text(ratio), l0, "")
        return None
    if (flat.get("kind", default.kind.value) != "rounded" or "flat.length" in over
            or "length" in _section(config, "flat")
            or math.isclose(depth, default.depth, rel_tol=1e-9)):
        return None
    if "flat.depth" not in over and "depth" not in _section(config, "flat"):
        return None
    length = PAPER_LENGTH_RATIO * new_flat_length(depth, radius)
    over["flat.length"] = length
    given = origins.get("flat.depth")
    origins["flat.length"] = Origin(
        given.option if given else f"--config {getattr(args, 'config', '')}",
        f"{given.typed if given else ''} (a rounded flat {PAPER_LENGTH_RATIO:g} l0 = "
        f"{length / MM:.4g} mm long)".strip(), MM, "mm")
    return (f"rounded flat {depth / MM:g} mm deep: length {length / MM:.4g} mm, the paper's "
            f"ratio {PAPER_LENGTH_RATIO:g} to the new flat of that depth ({new_flat_length(depth, radius) / MM:.4g} "
            f"mm; the 0.9 mm flat is 100 mm long); --length or --length-ratio sets it")


def _fit_run_in(config, over, user_run_in):
    """The model of ``config`` and ``over``, with its run-in shortened (unless the user set
    it) when an extra flat's earlier impact would fall into it
    (:func:`wheelrail.plan.policy.fit_run_in`: an extra flat half a turn on hits pi R =
    1.41 m before the main impact); and the note that says so (None otherwise)."""
    from ..model.parameters import Model
    from ..plan.policy import fit_run_in

    try:
        return Model.from_layers(config, over), None
    except ParameterError as exc:
        if user_run_in or getattr(exc, "field", None) != "Run.run_in":
            raise
        try:
            probe = Model.from_layers(config, {**over, "run.run_in": 0.1})
        except WheelrailError:
            raise exc from None
        default = Model().run.run_in
        try:
            run_in = fit_run_in(probe, run_in=default)
        except ParameterError:
            raise exc from None       # not the extra flats: the wheel itself is too small
        over["run.run_in"] = run_in
        return Model.from_layers(config, over), (
            f"run-in shortened to {run_in:g} m (from {default:g} m) so that no earlier impact "
            f"of the extra flats falls into it; --run-in sets it")


def _with_preset(config: dict, preset):
    """``config`` with ``--preset`` at its top (the config's own ``preset`` must agree)."""
    if preset is None:
        return config
    own = config.get("preset")
    if own is not None and own != preset:
        raise ConfigError(f"--preset {preset} and the config file's preset = {own!r} disagree; "
                          f"give one")
    return {**config, "preset": preset}


def build_model(args, *, new_flat_depths=(), positions=None):
    """The Model the options describe and the notes on what was adjusted.

    One way for every command: the defaults, then the ``--config`` file as a table
    (:func:`wheelrail.model.parameters.read_config`), then the options as overrides of single
    fields in SI (:func:`wheelrail.cli.overrides.overrides_from_args`; ``--distance`` and the irregularity options,
    which add to the file's items), validated once
    (:meth:`wheelrail.model.parameters.Model.from_layers`).  An error about a field that an option
    set is restated with the option, the value as typed and the valid range in the option's
    units.  Then:

    * options with no effect (``--length`` without a rounded flat, ``--depth`` on a round
      wheel, ``--seed`` without a spectrum) are errors;
    * the contact window is widened for the deepest new flat where it is too short
      (:func:`wheelrail.plan.policy.choose_window`), unless ``--half-window``, ``--set
      contact.half_window`` or the file set it (then a short window stays an error of
      :func:`wheelrail.plan.checks.check_window`);
    * the run is extended over the rail joints, rail defects and extra-flat impacts after
      its end (:func:`wheelrail.plan.policy.cover_run`, up to a run-out of 20 m),
      unless ``--distance``, ``--set run.run_out`` or the file set the run-out (then one
      outside is an error); one before the run's start is always an error.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (speed in km/h, lengths in mm, ...; converted to SI here).
    new_flat_depths : sequence of float, m
        Depths of further new flats the model must hold (a study's grid); None in it stands
        for the depth of the model's flat.
    positions : sequence of float, optional
        Impact positions the run must cover the irregularities at (a study's grid).

    Returns
    -------
    model : wheelrail.model.parameters.Model
    notes : list of str
        What was adjusted automatically, for the user.

    Raises
    ------
    ParameterError, ConfigError
        Bad options or config (exit status 2 on the command line).
    """
    from ..model.parameters import Run, merge_layers, read_config
    from ..plan.policy import choose_window, cover_run, fit_track_to_vehicle

    config = read_config(args.config) if getattr(args, "config", None) else {}
    config = _with_preset(config, getattr(args, "preset", None))
    over, origins = overrides_from_args(args)
    try:
        merged = merge_layers(config, over)
        distance = getattr(args, "distance", None)
        run_in = _section(merged, "run").get("run_in", Run.__dataclass_fields__["run_in"].default)
        if not isinstance(run_in, (int, float)) or isinstance(run_in, bool):
            distance = None           # the run-in itself is invalid: the validation says so
        if distance is not None:
            if math.isfinite(distance) and not distance - run_in > 0:
                raise ParameterError(f"--distance {typed_text(distance)} m must exceed the run-in "
                                     f"Run.run_in = {run_in!r} m; valid range "
                                     f"({run_in:g}, {run_in + 100:g}] m")
            if "run.run_out" in over:
                raise ParameterError(f"{origins['run.run_out'].text()} and --distance "
                                     f"{typed_text(distance)} both set run.run_out; give one")
            over["run.run_out"] = float(distance) - float(run_in)
            origins["run.run_out"] = Origin("--distance", typed_text(distance), 1.0, "m", float(run_in))
        length_note = _rounded_length(args, merged, config, over, origins)
        if length_note:
            merged = merge_layers(config, over)
        irr_over, took = _irregularity_overrides(args, merged)
        over.update(irr_over)
        user_run_in = ("run.run_in" in over or "run_in" in _section(config, "run")
                       or distance is not None)
        model, run_in_note = _fit_run_in(config, over, user_run_in)
    except (ParameterError, ConfigError) as exc:
        raise restate(exc, origins) from None
    _check_no_ops(args, model, took, origins)
    args.origins = origins            # the CLI restates the library's warnings with them
    notes = [n for n in (run_in_note, length_note) if n]
    notes += _config_speed_note(args, config, over)
    chosen = "contact.half_window" in over or "half_window" in _section(config, "contact")
    try:                              # the user's window: one too short is an error
        model, note = choose_window(model, new_flat_depths, chosen=chosen)
    except ParameterError as exc:
        raise restate(exc, origins) from None
    notes += [f"{note}; --half-window sets it"] if note else []
    user_run_out = "run.run_out" in over or "run_out" in _section(config, "run")
    covered = cover_run(model, positions, extend=not user_run_out)
    if covered is not model:
        notes.append(f"run-out raised from {model.run.run_out:g} m to "
                     f"{covered.run.run_out:.4g} m so that the run passes the rail joints, "
                     f"defects and flat impacts after its end; --distance sets it")
    model = covered
    chosen = "track.n_bays" in over or "n_bays" in _section(config, "track")
    model, note = fit_track_to_vehicle(model, chosen=chosen)
    notes += [note] if note else []
    return model, notes


def study_model_options(grid, flats) -> dict:
    """What the base model of a study must hold, as keywords of :func:`model_from_args`.

    The window must hold the deepest new flat of the grid (when ``new`` is among the flat
    types: the grid's depths, or the model's own depth), and the run must cover the
    irregularities at the first and the last impact position.

    Parameters
    ----------
    grid : dict
        :func:`wheelrail.cli.values.grid_from_args` of the study.
    flats : list of str
        The study's flat types.
    """
    out = {}
    if "new" in flats:
        out["new_flat_depths"] = list(grid.get("depths") or [None])
    positions = grid.get("positions")
    if isinstance(positions, int):
        positions = [i / positions for i in range(positions)] if positions > 0 else None
    if positions:
        out["positions"] = list(positions)
    return out


def check_study_options(args, flats) -> None:
    """A study's options that would have no effect are errors: ``--length`` or
    ``--length-ratio`` without rounded flats, ``--depths`` with round wheels only.

    Parameters
    ----------
    args : argparse.Namespace
    flats : list of str
        The study's flat types (``--flat``).
    """
    if "rounded" not in flats:
        for dest, option in (("length_mm", "--length"), ("length_ratio", "--length-ratio")):
            value = getattr(args, dest, None)
            if value is not None:
                raise ParameterError(
                    f"{option} {typed_text(value)}: the study has no rounded flats (--flat "
                    f"{','.join(flats)}); {option} sets the length of rounded flats, a new "
                    f"flat's length follows from its depth")
    if flats and set(flats) == {"none"} and getattr(args, "depths", None) is not None:
        raise ParameterError(f"--depths {args.depths}: the study has round wheels only (--flat "
                             f"none); give --flat new or rounded")


def model_from_args(args, *, new_flat_depths=(), positions=None):
    """The Model the options describe (:func:`build_model`); its notes go to stderr.

    Parameters
    ----------
    args : argparse.Namespace
    new_flat_depths : sequence of float, m
        See :func:`build_model`.
    positions : sequence of float, optional
        See :func:`build_model`.

    Returns
    -------
    wheelrail.model.parameters.Model
    """
    model, notes = build_model(args, new_flat_depths=new_flat_depths, positions=positions)
    for note in notes:
        print(f"wheelrail: note: {note}", file=sys.stderr)
    return model
