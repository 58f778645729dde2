"""The ``cmsim`` command line: a thin shell that parses, calls the library and reports.

Heavy modules (numpy, scipy, matplotlib, numba) are imported inside the
commands, so ``cmsim --help`` answers at once. Every user error, from click or
from the library (:class:`cmsim.errors.InputError`), ends in one line on stderr
and exit code 2, without a traceback; a failing environment
(:class:`~cmsim.errors.EnvironmentFailure`: a full disk, a refused permission,
a killed worker) and a damaged dataset (:class:`~cmsim.errors.DamagedDataset`)
end in one line and exit code 1. Anything else is a bug: one line
``cmsim: internal error: <type>: <message>`` and exit code 1 (the traceback
with ``CMSIM_TRACEBACK=1``); an interrupt is one line and exit code 130.
"""

from __future__ import annotations

import json
import os
import sys
import traceback
from pathlib import Path

import click

from . import __version__
from .errors import DamagedDataset, EnvironmentFailure, InputError

__all__ = ["cli", "main", "run"]


class _Default:
    """A click default read from a dataclass field when it is needed (``cmsim --help`` imports nothing).

    ``module`` is a module of cmsim (``"dynamics.options"``), ``owner`` the frozen dataclass in it that
    owns the default, ``name`` its field; click shows the value in the help (``str``) and calls it for
    the default.
    """

    def __init__(self, module: str, owner: str, name: str):
        self.module, self.owner, self.name = module, owner, name

    def __call__(self):
        import importlib

        from .validation import field_default

        cls = getattr(importlib.import_module(f"{__package__}.{self.module}"), self.owner)
        return field_default(cls, self.name)

    def __str__(self) -> str:
        return str(self())


#: the dataclasses whose field defaults options show: (module, class)
_RUN = ("dynamics.options", "RunOptions")
_PAPER = ("studies.paper", "PaperOptions")
_FE = ("contact.fe_compliance", "FESettings")


def _field_option(option: str, kind, help_text: str, owner: tuple[str, str] = _RUN, field: str | None = None):
    """An option with the default of field ``field`` of ``owner`` (default: the field named like the option,
    ``--sample-rate-hz``: ``sample_rate_hz``), shown in the help."""
    name = option.lstrip("-").replace("-", "_")
    default = _Default(*owner, field or name)
    return click.option(option, name, type=kind, default=default, show_default=True, help=help_text)


# -- options that several commands share: each defined once ---------------------------------------------------

#: --transmission: a transmission TOML, or the paper's
_transmission_option = click.option(
    "--transmission", "transmission_file", type=str, default=None, help="Transmission TOML (default: the paper's)."
)
#: --workers: worker processes of a pool (checked by :func:`_check_count`)
_workers_option = click.option("--workers", type=int, default=None, help="Worker processes (default: all cores).")


def _json_option(help_text: str = "Print the figures as JSON."):
    """--json: print JSON to stdout instead of the text lines."""
    return click.option("--json", "as_json", is_flag=True, help=help_text)


def _plot_option(dest: str, help_text: str):
    """--plot: a PNG file or a folder the command draws in (checked by the command)."""
    return click.option("--plot", dest, type=str, default=None, help=help_text)


def _compliance_option(*decls: str, help_text: str):
    """The global tooth compliance model of the mesh: analytic or plane finite elements."""
    return click.option(
        *decls, type=click.Choice(["analytic", "fe"]), default="analytic", show_default=True, help=help_text
    )


def _settle_option(owner: tuple[str, str]):
    """--settle-s: the time integrated and discarded before a record [s], with the default of ``owner``."""
    return _field_option("--settle-s", float, "Integrated and discarded [s].", owner)


def _check_count(option: str, value: int | None) -> None:
    """A count option (workers, records): None or >= 1."""
    if value is not None and value < 1:
        raise InputError(option, f"{value} is not allowed; allowed: >= 1")


def _emit_json(obj) -> None:
    click.echo(json.dumps(obj, indent=2, sort_keys=False))


def _load_transmission(path: str | None, *, allow_train: bool = False):
    """The one-stage transmission of ``--transmission`` (either file form), or a one-line refusal of a train.

    ``allow_train``: a train of more than one stage is returned as the Drivetrain instead.
    """
    from .drivetrain import one_stage_transmission
    from .io.transmission_file import load_drivetrain
    from .transmission import paper_transmission
    from .transmission_config import describe_train

    if path is None:
        return paper_transmission()
    train = load_drivetrain(path)
    transmission = one_stage_transmission(train)
    if transmission is None and allow_train:
        return train
    if transmission is None:
        command = click.get_current_context().info_name
        raise InputError(
            "--transmission",
            f"'{path}' describes a {describe_train(train)}; cmsim {command} handles one mesh (a one-stage train: "
            f"two shafts of bearing, gear, bearing) so far",
        )
    return transmission


def _check_plot_path(path: str | None, option: str = "--plot") -> Path | None:
    """The PNG path given with ``option``, checked: a .png file in a folder that exists."""
    if path is None:
        return None
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise InputError(option, f"'{path}' must be a .png file")
    if out.parent != Path("") and not out.parent.is_dir():
        raise InputError(option, f"folder '{out.parent}' does not exist")
    return out


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="cmsim")
def cli():
    """cmsim: physics-based synthetic vibration data for gearbox condition monitoring."""


@cli.command(short_help="Tooth, mesh and bearing geometry of a transmission.")
@_transmission_option
@_json_option("Print one JSON object to stdout.")
@_plot_option("plot_path", "Draw a tooth and the pair in mesh to this PNG.")
def geometry(transmission_file, as_json, plot_path):
    """Generated tooth radii, contact ratio and bearing frequencies of a transmission.

    For a train of several meshes: each mesh's figures (driver as gear1) and its mesh frequency order
    over the input shaft's speed, each shaft's speed factor and position, each bearing's orders per
    revolution of its shaft; --plot then writes one PNG per mesh, the mesh's name appended to the file's.
    """
    from .geometry.summary import geometry_summary
    from .transmission import Transmission

    out = _check_plot_path(plot_path)
    transmission = _load_transmission(transmission_file, allow_train=True)
    if not isinstance(transmission, Transmission):
        _train_geometry(transmission, as_json, out)
        return
    summary, pair = geometry_summary(transmission)
    if out is not None:
        from .plots.geometry import plot_geometry

        plot_geometry(pair, out)
    if as_json:
        _emit_json(summary)
    else:
        _print_geometry(summary)
        if out is not None:
            click.echo(f"plot written to {out}")


def _train_geometry(train, as_json: bool, out: Path | None) -> None:
    from .geometry.summary import train_geometry_summary

    summary, pairs = train_geometry_summary(train)
    written = []
    if out is not None:
        from .plots.geometry import plot_geometry

        for name, pair in pairs.items():
            written.append(plot_geometry(pair, out.with_name(f"{out.stem}_{name}{out.suffix}")))
    if as_json:
        _emit_json(summary)
        return
    click.echo(f"train {summary['train']}")
    for name, s in summary["shafts"].items():
        x, y = s["position_m"]
        click.echo(f"shaft {name}: speed factor {s['speed_factor']:+.6g}, centre ({x * 1e3:.4f}, {y * 1e3:.4f}) mm")
    for name, m in summary["meshes"].items():
        click.echo(
            f"mesh {name} ({m['driver']} -> {m['driven']}): {m['gear1']['teeth']}:{m['gear2']['teeth']} teeth, "
            f"centre distance {m['center_distance_m'] * 1e3:.4f} mm, GMF order {m['gmf_order']:.6g} x input speed"
        )
        _print_pair(m, (m["driver"], m["driven"]), prefix="  ")
    _print_bearings(summary["bearings"])
    for path in written:
        click.echo(f"plot written to {path}")


def _print_geometry(summary: dict) -> None:
    _print_pair(summary, ("gear1", "gear2"))
    _print_bearings(summary["bearings"])


def _print_pair(summary: dict, names: tuple[str, str], prefix: str = "") -> None:
    for key, name in zip(("gear1", "gear2"), names, strict=True):
        g = summary[key]
        click.echo(
            f"{prefix}{name}: pitch {g['pitch_radius_m'] * 1e3:.4f} mm, base {g['base_radius_m'] * 1e3:.4f} mm, "
            f"tip {g['tip_radius_m'] * 1e3:.4f} mm, root {g['root_radius_m'] * 1e3:.4f} mm, "
            f"form {g['form_radius_m'] * 1e3:.4f} mm, SAP {g['sap_radius_m'] * 1e3:.4f} mm"
        )
    click.echo(
        f"{prefix}contact ratio {summary['contact_ratio']:.4f} (generated, tip rounding included), "
        f"{summary['contact_ratio_sharp_tips']:.4f} (sharp tips, ISO 21771)"
    )


def _print_bearings(bearings: dict) -> None:
    for node, b in bearings.items():
        click.echo(
            f"bearing {node}: pitch diameter {b['pitch_diameter_m'] * 1e3:.4f} mm, diametral clearance "
            f"{b['diametral_clearance_m'] * 1e6:.2f} um, FTF {b['ftf_order']:.4f}, BPFO {b['bpfo_order']:.4f}, "
            f"BPFI {b['bpfi_order']:.4f}, BSF {b['bsf_order']:.4f} x shaft speed"
        )


@cli.command(short_help="Loaded tooth contact analysis: the mesh table at one or more torques.")
@click.option(
    "--torque-nm",
    "torques",
    type=float,
    multiple=True,
    required=True,
    help="Torque on the mesh's driving gear (gear 1) [N m]; repeat to overlay several torques.",
)
@_transmission_option
@click.option(
    "--mesh", "mesh_name", default=None, help="The mesh of a train (its name in the file; default: the only one)."
)
@_field_option("--positions", int, "Positions per mesh period (>= 8).")
@_compliance_option(
    "--method", help_text="Global tooth compliance model: analytic beam + fillet foundation, or plane finite elements."
)
@click.option(
    "--compare",
    default=None,
    metavar="METHODS",
    help="Compare compliance methods side by side, e.g. 'analytic,fe' (overrides --method).",
)
@_field_option("--fe-density", int, "Mesh density of the FE compliance (>= 1).", _FE, "density")
@click.option(
    "--plane",
    type=click.Choice(["plane_strain", "plane_stress"]),
    default="plane_strain",
    show_default=True,
    help="Plane model of the tooth compliance.",
)
@click.option(
    "--no-cache",
    is_flag=True,
    help="Recompute the tables and FE influence tensors instead of using the cache.",
)
@_json_option()
@_plot_option("plot_path", "Draw STE, pair forces and stiffness to this PNG.")
def mesh(
    torques, transmission_file, mesh_name, positions, method, compare, fe_density, plane, no_cache, as_json, plot_path
):
    """Static transmission error, load sharing and per-pair mesh stiffness over one mesh period (of one mesh)."""
    from .contact.fe_compliance import FESettings
    from .contact.ltca import METHODS, ContactModel
    from .io.mesh_tables import mesh_table
    from .stiffness import single_pair_stiffness
    from .stiffness.summary import table_summary

    out = _check_plot_path(plot_path)
    for t in torques:
        if not t > 0 or t != t or t == float("inf"):
            raise InputError("--torque-nm", f"{t} is not allowed; allowed: a finite torque > 0")
    if positions < 8:
        raise InputError("--positions", f"{positions} is not allowed; allowed: >= 8")
    methods = [method]
    if compare is not None:
        methods = [m.strip() for m in compare.split(",") if m.strip()]
        allowed = ", ".join(f"'{m}'" for m in METHODS)
        for m in methods:
            if m not in METHODS:
                raise InputError("--compare", f"'{m}' is not a compliance method; allowed: {allowed}")
        if len(set(methods)) < 2:
            raise InputError("--compare", f"'{compare}' names fewer than two methods; allowed: two of {allowed}")
        methods = list(dict.fromkeys(methods))
    transmission = _mesh_transmission(transmission_file, mesh_name)
    fe = None
    if "fe" in methods:
        from .fe.gear_mesh import check_fe_density
        from .geometry.pair import pair_geometry
        from .validation import check_int as _check_int

        fe = FESettings(density=_check_int("--fe-density", fe_density, ge=1, le=16))
        pair = pair_geometry(transmission)
        for tooth, gear in ((pair.tooth1, transmission.gear1), (pair.tooth2, transmission.gear2)):
            check_fe_density(tooth, gear.bore_radius_m, fe.density, "--fe-density")
    tables, summaries = [], {}
    for m in methods:
        influence = None
        if m == "fe":
            from .io.fe_cache import pair_influences

            if sys.stderr.isatty():
                click.echo("fe: influence matrices of both gears, from the cache or computed once per design", err=True)
            influence = pair_influences(transmission, plane, fe, cache=not no_cache)
        model = ContactModel(transmission, method=m, plane=plane, fe=fe if m == "fe" else None, influence=influence)
        summaries[m] = []
        for torque in torques:
            table, _ = mesh_table(
                transmission,
                torque,
                positions=positions,
                method=m,
                plane=plane,
                fe=fe if m == "fe" else None,
                cache=not no_cache,
                influence=influence,
            )
            tables.append(table)
            summaries[m].append(table_summary(table, single_pair_stiffness(model, torque)))
    if out is not None:
        from .plots.mesh import plot_mesh_tables

        plot_mesh_tables(tables, out)
    if compare is not None:
        from .stiffness.summary import compare_summaries

        report = compare_summaries(summaries)
        if as_json:
            _emit_json(report)
            return
        for m in methods:
            for s in summaries[m]:
                _echo_mesh_summary(s, prefix=f"{m:>8}  ")
        for row in report["differences"]:
            click.echo(
                f"{row['method']} vs {methods[0]} at {row['torque_nm']:g} N m: mesh stiffness "
                f"{row['mesh_stiffness_rel']:+.1%}, single pair {row['single_pair_stiffness_rel']:+.1%}, "
                f"STE p-p {row['ste_pp_rel']:+.1%}"
            )
    else:
        flat = summaries[method]
        if as_json:
            _emit_json(flat[0] if len(flat) == 1 else {"tables": flat})
            return
        for s in flat:
            _echo_mesh_summary(s)
    if out is not None:
        click.echo(f"plot written to {out}")


def _mesh_transmission(path: str | None, mesh_name: str | None):
    """The one-stage transmission of ``--transmission``'s mesh ``--mesh`` (the only mesh when not given)."""
    from .drivetrain import paper_drivetrain
    from .io.transmission_file import load_drivetrain

    train = paper_drivetrain() if path is None else load_drivetrain(path)
    names = [m.name for m in train.meshes]
    listed = ", ".join(f"'{n}'" for n in names)
    if mesh_name is None:
        if len(names) > 1:
            raise InputError("--mesh", f"not given; the train has {len(names)} meshes; allowed: one of {listed}")
        mesh_name = names[0]
    if mesh_name not in names:
        raise InputError("--mesh", f"'{mesh_name}' is not a mesh of the train; allowed: {listed}")
    return train.mesh_pair(mesh_name)


@cli.command(short_help="The tip relief of least static transmission error at a design torque.")
@click.option("--torque-nm", type=float, required=True, help="Design torque on the mesh's driving gear [N m].")
@_transmission_option
@click.option(
    "--mesh", "mesh_name", default=None, help="The mesh of a train (its name in the file; default: the only one)."
)
@click.option(
    "--shape", type=click.Choice(["linear", "parabolic"]), default="linear", show_default=True, help="Relief shape."
)
@click.option(
    "--length-mm",
    type=float,
    default=None,
    help="Relief length of both gears along the line of action from the tip circle [mm] "
    "(default: from the highest point of single-tooth contact).",
)
@click.option("--optimise-length", is_flag=True, help="Search the relief length too.")
@click.option("--positions", type=int, default=64, show_default=True, help="Positions per mesh period (>= 8).")
@_json_option()
def relief(torque_nm, transmission_file, mesh_name, shape, length_mm, optimise_length, positions, as_json):
    """Tip relief amount (the same on both gears) that minimises the STE peak-to-peak at a design torque."""
    from .stiffness.relief import optimal_tip_relief

    if not torque_nm > 0 or torque_nm != torque_nm or torque_nm == float("inf"):
        raise InputError("--torque-nm", f"{torque_nm} is not allowed; allowed: a finite torque > 0")
    if positions < 8:
        raise InputError("--positions", f"{positions} is not allowed; allowed: >= 8")
    if optimise_length and length_mm is not None:
        raise InputError("--length-mm", "is given with --optimise-length; allowed: one of the two")
    transmission = _mesh_transmission(transmission_file, mesh_name)
    try:
        best = optimal_tip_relief(
            transmission,
            torque_nm,
            length_mm=length_mm,
            optimise_length=optimise_length,
            shape=shape,
            positions=positions,
        )
    except InputError as err:
        if err.field.endswith("tip_relief_length_mm"):
            raise InputError("--length-mm", err.reason) from None
        raise
    report = {
        "torque_nm": best.torque_nm,
        "tip_relief_um": best.relief_um,
        "tip_relief_length_mm": list(best.length_mm),
        "relief_shape": best.shape,
        "ste_pp_m": best.ste_pp_m,
        "ste_pp_unmodified_m": best.ste_pp_unmodified_m,
        "contact_ratio_loaded": best.contact_ratio_loaded,
    }
    if as_json:
        _emit_json(report)
        return
    click.echo(
        f"{best.torque_nm:g} N m: {best.shape} tip relief {best.relief_um:.2f} um over "
        f"{best.length_mm[0]:.3f} mm (gear 1) and {best.length_mm[1]:.3f} mm (gear 2) from the tip circle; "
        f"STE p-p {best.ste_pp_m * 1e6:.3f} um (unmodified {best.ste_pp_unmodified_m * 1e6:.3f} um), "
        f"loaded contact ratio {best.contact_ratio_loaded:.3f}"
    )


def _echo_mesh_summary(s: dict, prefix: str = "") -> None:
    click.echo(
        f"{prefix}{s['torque_nm']:g} N m: STE mean {s['ste_mean_m'] * 1e6:.3f} um, p-p {s['ste_pp_m'] * 1e6:.3f} um, "
        f"mesh stiffness {s['mesh_stiffness_mean_n_per_m'] / 1e6:.2f} N/um, single pair "
        f"{s['single_pair_stiffness_n_per_m'] / 1e6:.2f} N/um, loaded contact ratio "
        f"{s['contact_ratio_loaded']:.3f}, up to {s['max_pairs_loaded']} pairs"
    )


@cli.command(short_help="Integrate the dynamic model (the seed's pair or a train) at one operating point.")
@click.option("--torque-nm", type=float, default=None, help="Load torque on the output [N m] (or --torque-profile).")
@click.option("--speed-rpm", type=float, default=None, help="Imposed input speed [rpm] (or --speed-profile).")
@click.option(
    "--torque-profile",
    type=str,
    default=None,
    help="Load torque over time [N m]: constant:V, ramp:START,END,START_S,END_S, step:BEFORE,AFTER,TIME_S[,RISE_S], "
    "sine:MEAN,AMPLITUDE,FREQUENCY_HZ[,PHASE_DEG], runup:START,END,START_S,END_S or table:FILE.csv (time_s, value).",
)
@click.option(
    "--speed-profile",
    type=str,
    default=None,
    help="Input speed over time [rpm], same syntax as --torque-profile; the imposed angle is its integral.",
)
@_field_option(
    "--mesh-model",
    click.Choice(["precalculated", "original"]),
    "Mesh force from the table at one torque, or from the load sharing solved at every step.",
)
@click.option("--duration-s", type=float, required=True, help="Recorded duration [s] (after the settle time).")
@click.option(
    "--friction",
    type=float,
    default=None,
    help="Mesh friction coefficient (default: the transmission's friction_coefficient).",
)
@_field_option("--cage-slip", float, "Std of each ball's sliding against the cage, fraction of the ball spacing.")
@click.option("--mesh-torque-nm", type=float, default=None, help="Torque of the mesh table (default: the run's).")
@_field_option("--seed", int, "Seed of the random draws.")
@_field_option("--sample-rate-hz", float, "Output sample rate [Hz].")
@_settle_option(_RUN)
@click.option("--substeps", type=int, default=None, help="RK4 steps per sample (default: from the highest mode).")
@_field_option("--method", click.Choice(["rk4", "dop853"]), "Compiled RK4 kernel, or the DOP853 reference path.")
@_compliance_option(
    "--compliance", help_text="Global tooth compliance of the mesh model: analytic, or plane finite elements."
)
@_transmission_option
@click.option("-o", "--output", type=str, default=None, help="Write the record to this Parquet file.")
@_json_option()
@_plot_option("plot_dir", "Draw DTE, orbits, pair forces and spectrum in this folder.")
def simulate(
    torque_nm, speed_rpm, torque_profile, speed_profile, compliance, transmission_file, output, as_json, plot_dir, **run
):
    """Static equilibrium, settle, then the record of bearing forces, DTE, orbits and mesh forces."""
    # ``run``: the options named after fields of RunOptions (--duration-s, --friction, --seed, ...), as given
    from .dynamics.options import RunOptions

    out_path = Path(output) if output else None
    if out_path is not None:
        if out_path.suffix.lower() != ".parquet":
            raise InputError("-o", f"'{output}' must be a .parquet file")
        if out_path.parent != Path("") and not out_path.parent.is_dir():
            raise InputError("-o", f"folder '{out_path.parent}' does not exist")
    if plot_dir is not None and not Path(plot_dir).is_dir():
        raise InputError("--plot", f"folder '{plot_dir}' does not exist")
    from .engine.profiles import parse_profile

    profiles = {}
    for option, value, text, allow_zero in (
        ("--torque-nm", torque_nm, torque_profile, False),
        ("--speed-rpm", speed_rpm, speed_profile, True),
    ):
        other = option.replace("-nm", "-profile").replace("-rpm", "-profile")
        if value is None and text is None:
            raise InputError(option, f"is missing; give {option} or {other}")
        if value is not None and text is not None:
            raise InputError(other, f"and {option} are both given; allowed: one of them")
        if text is not None:
            profiles[option] = parse_profile(text, other).check(other, allow_zero=allow_zero)
    if "--speed-rpm" in profiles and not profiles["--speed-rpm"].maximum() > 0.0:
        raise InputError("--speed-profile", "never exceeds 0 rpm; allowed: a speed > 0 at some time")
    torque_nm = profiles["--torque-nm"].maximum() if "--torque-nm" in profiles else torque_nm
    speed_rpm = profiles["--speed-rpm"].maximum() if "--speed-rpm" in profiles else speed_rpm
    options = RunOptions(
        torque_nm=torque_nm,
        speed_rpm=speed_rpm,
        torque_profile=profiles.get("--torque-nm"),
        speed_profile=profiles.get("--speed-rpm"),
        **run,
    )
    transmission = _load_transmission(transmission_file, allow_train=True)
    from .drivetrain import Drivetrain

    if isinstance(transmission, Drivetrain):
        _simulate_train(
            transmission,
            options,
            limit_option="--torque-profile" if "--torque-nm" in profiles else "--torque-nm",
            compliance=compliance,
            out_path=out_path,
            as_json=as_json,
            plot_dir=plot_dir,
        )
        return
    from .dynamics.limits import contact_torque_limit_nm

    limit_nm = contact_torque_limit_nm(transmission) * transmission.gear2.teeth / transmission.gear1.teeth
    if torque_nm > limit_nm:
        raise InputError(
            "--torque-profile" if "--torque-nm" in profiles else "--torque-nm",
            f"{torque_nm!r} N m is above the limit {limit_nm:.6g} N m of this transmission; the tooth contact law "
            "(Weber-Banaschek) stiffens only up to that single-pair load",
        )
    from .dynamics.simulate import simulate as run_simulation
    from .features.record_summary import record_summary
    from .io.mesh_tables import table_getters

    get_table, get_compliance = table_getters(
        transmission, positions=options.positions, faults=options.gear_faults, method=compliance
    )
    record = run_simulation(transmission, options, get_table=get_table, get_compliance=get_compliance)
    summary = record_summary(record, transmission.gear1.teeth, speed_rpm)
    if out_path is not None:
        from .io.records import write_records

        write_records(out_path, [record], ["0"])
    plots = []
    if plot_dir is not None:
        from .geometry.pair import pair_geometry
        from .plots.dynamics import plot_record
        from .units import rpm_to_hz

        plots = plot_record(
            record,
            Path(plot_dir),
            gmf_hz=summary["gmf_hz"],
            radial_play_m={n: b.radial_play_m for n, b in transmission.bearings.items()},
            torque_nm=record.meta["mesh_torque_nm"] or torque_nm * transmission.gear1.teeth / transmission.gear2.teeth,
            base_radius1_m=pair_geometry(transmission).tooth1.base_radius_m,
            slowest_shaft_hz=rpm_to_hz(speed_rpm) * min(1.0, transmission.gear1.teeth / transmission.gear2.teeth),
        )
    if as_json:
        _emit_json(summary)
        _echo_plots(plots, err=True)
        return
    click.echo(
        f"{record.samples} samples at {record.sample_rate_hz:g} Hz in {summary['wall_s']:.2f} s: mean mesh force "
        f"{summary['mesh_force_mean_n']:.2f} N, DTE mean {summary['dte_mean_m'] * 1e6:.3f} um, "
        f"p-p {summary['dte_pp_m'] * 1e6:.3f} um"
    )
    click.echo(
        "GMF harmonics of bearing 1b1 (LOA): " + ", ".join(f"{a:.2f}" for a in summary["gmf_harmonics_n"]) + " N"
    )
    _echo_plots(plots)
    if out_path is not None:
        click.echo(f"record written to {out_path}")


def _echo_plots(paths, *, err: bool = False) -> None:
    """Name the figures a command wrote (on stderr when stdout carries JSON)."""
    for path in paths:
        click.echo(f"plot written to {path}", err=err)


def _check_train_torque(train, options, limit_option: str) -> None:
    """Refuse a load torque (or a first-mesh table torque) beyond the contact law of a train's meshes."""
    from .dynamics.trains import refuse_train_torques

    refuse_train_torques(train, options.torque_nm, limit_option, options.mesh_torque_nm, "--mesh-torque-nm")


def _simulate_train(train, options, *, limit_option: str, compliance: str, out_path, as_json: bool, plot_dir):
    """``cmsim simulate`` on a drivetrain of several meshes: run, summary per mesh, record, figures."""
    from .dynamics.simulate import simulate as run_simulation
    from .features.record_summary import train_record_summary
    from .io.mesh_tables import train_table_getters

    _check_train_torque(train, options, limit_option)
    get_table, get_compliance = train_table_getters(positions=options.positions, method=compliance)
    record = run_simulation(train, options, get_table=get_table, get_compliance=get_compliance)
    summary = train_record_summary(record, train, options.speed_rpm)
    if out_path is not None:
        from .io.records import write_records

        write_records(out_path, [record], ["0"])
    plots = []
    if plot_dir is not None:
        from .plots.dynamics import plot_train_record

        plots = plot_train_record(
            record, train, Path(plot_dir), speed_rpm=options.speed_rpm, torque_nm=options.torque_nm
        )
    if as_json:
        _emit_json(summary)
        _echo_plots(plots, err=True)
        return
    click.echo(
        f"{record.samples} samples at {record.sample_rate_hz:g} Hz in {summary['wall_s']:.2f} s, "
        f"{len(summary['meshes'])} meshes:"
    )
    for name, m in summary["meshes"].items():
        click.echo(
            f"mesh {name} ({m['driver']} -> {m['driven']}, GMF {m['gmf_hz']:.2f} Hz): mean force "
            f"{m['mesh_force_mean_n']:.2f} N, DTE mean {m['dte_mean_m'] * 1e6:.3f} um, p-p {m['dte_pp_m'] * 1e6:.3f} um"
        )
        click.echo(
            f"  GMF harmonics of bearing {m['bearing']} (LOA): "
            + ", ".join(f"{a:.2f}" for a in m["gmf_harmonics_n"])
            + " N"
        )
    _echo_plots(plots)
    if out_path is not None:
        click.echo(f"record written to {out_path}")


@cli.command(short_help="Modes of the drivetrain linearised at a torque: frequencies, damping, mesh energy.")
@click.option("--torque-nm", type=float, default=100.0, show_default=True, help="Load torque on the output [N m].")
@click.option(
    "--mesh-stiffness",
    type=click.Choice(["mean", "min", "max"]),
    default="mean",
    show_default=True,
    help="Mesh averaged over its cycle, or the system frozen at its least or greatest mesh stiffness.",
)
@click.option(
    "--friction",
    type=float,
    default=None,
    help="Mesh friction coefficient (default: the transmission's friction_coefficient).",
)
@_compliance_option("--compliance", help_text="Global tooth compliance of the mesh: analytic or plane finite elements.")
@_transmission_option
@_json_option()
@_plot_option("plot_path", "Draw the modes (or with --campbell the Campbell diagram) to this PNG.")
@click.option("--campbell", is_flag=True, help="Draw a Campbell diagram (needs --plot and --speed-rpm).")
@click.option("--speed-rpm", "speed_range", type=str, default=None, metavar="MIN:MAX", help="Input speeds [rpm].")
def modes(
    torque_nm, mesh_stiffness, friction, compliance, transmission_file, as_json, plot_path, campbell, speed_range
):
    """Natural frequencies, damping ratios, mode shapes and each mode's share of the mesh strain energy.

    A train of several meshes (--transmission of a two-stage or idler train): the share of each mesh
    in its own column, each mesh's mesh mode (the mode with the largest share of that mesh), and with
    --campbell each mesh's GMF z_driver |s_driver| n / 60 and its harmonics.
    """
    out = _check_plot_path(plot_path)
    if not (torque_nm == torque_nm and 0.0 < torque_nm < float("inf")):
        raise InputError("--torque-nm", f"{torque_nm} is not allowed; allowed: a finite torque > 0")
    speeds = None
    if campbell:
        if speed_range is None:
            raise InputError("--campbell", "needs --speed-rpm MIN:MAX")
        if out is None:
            raise InputError("--campbell", "needs --plot PNG to draw the diagram in")
        speeds = _speed_range(speed_range)
    elif speed_range is not None:
        raise InputError("--speed-rpm", "is only for --campbell")
    from .dynamics.modes import modal_analysis
    from .dynamics.options import RunOptions
    from .io.mesh_tables import table_getters, train_table_getters
    from .transmission import Transmission

    options = RunOptions(torque_nm=torque_nm, speed_rpm=1000.0, duration_s=0.01, friction=friction)
    transmission = _load_transmission(transmission_file, allow_train=True)
    if isinstance(transmission, Transmission):
        get_table, get_compliance = table_getters(transmission, positions=options.positions, method=compliance)
    else:
        _check_train_torque(transmission, options, "--torque-nm")
        get_table, get_compliance = train_table_getters(positions=options.positions, method=compliance)
    result = modal_analysis(
        transmission,
        torque_nm,
        mesh_stiffness=mesh_stiffness,
        options=options,
        get_table=get_table,
        get_compliance=get_compliance,
    )
    if out is not None:
        if speeds is not None:
            from .plots.modes import plot_campbell

            plot_campbell(result, transmission, speeds, out)
        else:
            from .plots.modes import plot_modes

            plot_modes(result, out)
    if as_json:
        _emit_json(result.to_dict())
        return
    if len(result.cycle.mesh_names) > 1:
        _print_train_modes(result)
    else:
        _print_modes(result)
    if out is not None:
        click.echo(f"plot written to {out}")


def _print_modes(result) -> None:
    low, mean, high = result.mesh_stiffness_range_n_per_m
    click.echo(
        f"{result.torque_nm:g} N m: mesh stiffness {result.mesh_stiffness} {result.mesh_stiffness_n_per_m / 1e6:.2f} "
        f"N/um (over the cycle {low / 1e6:.2f} to {high / 1e6:.2f}, mean {mean / 1e6:.2f}); {len(result.modes)} modes, "
        f"{result.rigid_body_modes or 'no'} rigid-body mode{'' if result.rigid_body_modes == 1 else 's'}"
    )
    click.echo(f"{'mode':>4}  {'f [Hz]':>9}  {'zeta':>7}  {'mesh':>6}  dominant dofs (kinetic energy)")
    for i, m in enumerate(result.modes, start=1):
        mark = "  <- mesh mode" if m is result.mesh_mode else ""
        dominant = ", ".join(f"{name} {m.kinetic_energy_share[name]:.0%}" for name in m.dominant_dofs())
        click.echo(
            f"{i:>4}  {m.frequency_hz:9.1f}  {m.damping_ratio:7.4f}  {m.mesh_energy_share:6.1%}  {dominant}{mark}"
        )
    click.echo(f"mesh mode {result.mesh_mode_hz:.1f} Hz ({result.mesh_mode.mesh_energy_share:.1%} mesh strain energy)")


def _print_train_modes(result) -> None:
    names = result.cycle.mesh_names
    rigid = result.rigid_body_modes
    click.echo(
        f"{result.torque_nm:g} N m, mesh stiffness {result.mesh_stiffness}; {len(result.modes)} modes, "
        f"{rigid or 'no'} rigid-body mode{'' if rigid == 1 else 's'}; {result.cycle.times_s.size} positions over "
        f"{result.cycle.span_s * 1e3:.2f} ms at 1000 rpm"
    )
    for k, name in enumerate(names):
        low, mean, high = result.mesh_stiffness_ranges_n_per_m[name]
        click.echo(
            f"  {name}: stiffness {result.mesh_stiffnesses_n_per_m[name] / 1e6:.2f} N/um (over the cycle "
            f"{low / 1e6:.2f} to {high / 1e6:.2f}, mean {mean / 1e6:.2f}), GMF order "
            f"{result.mesh_frequency_orders[name]:.4g}, {result.cycle.mesh_cycles[k]:g} periods sampled"
        )
    head = "".join(f"  {name:>6}" for name in names)
    click.echo(f"{'mode':>4}  {'f [Hz]':>9}  {'zeta':>7}{head}  dominant dofs (kinetic energy)")
    for i, m in enumerate(result.modes, start=1):
        marks = [name for name in names if result.mesh_mode_of(name) is m]
        mark = f"  <- mesh mode of {', '.join(marks)}" if marks else ""
        shares = "".join(f"  {m.mesh_energy_shares[name]:6.1%}" for name in names)
        dominant = ", ".join(f"{name} {m.kinetic_energy_share[name]:.0%}" for name in m.dominant_dofs())
        click.echo(f"{i:>4}  {m.frequency_hz:9.1f}  {m.damping_ratio:7.4f}{shares}  {dominant}{mark}")
    for name in names:
        m = result.mesh_mode_of(name)
        share = m.mesh_energy_shares[name]
        click.echo(f"mesh mode of {name}: {m.frequency_hz:.1f} Hz ({share:.1%} of its strain energy)")


def _speed_range(text: str) -> tuple[float, float]:
    """``MIN:MAX`` input speeds [rpm]: two finite numbers, 0 <= MIN < MAX <= 1e5."""
    allowed = "allowed: MIN:MAX in rpm with 0 <= MIN < MAX <= 100000, e.g. 500:6000"
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        low, high = (float(p) for p in parts)
    except ValueError:
        raise InputError("--speed-rpm", f"'{text}' is not MIN:MAX; {allowed}") from None
    if not (low == low and high == high) or low < 0.0 or not low < high or high > 1e5:
        raise InputError("--speed-rpm", f"'{text}' is out of range; {allowed}")
    return low, high


def _storage_option(f):
    return click.option(
        "--storage-options",
        default=None,
        metavar="JSON",
        help="Options of the URL's file system as a JSON object (endpoint_url, key, secret, ...); default "
        "CMSIM_STORAGE_OPTIONS, else the file system's own environment (AWS_*, GOOGLE_*).",
    )(f)


def _storage_options(text: str | None) -> dict | None:
    """The parsed --storage-options; None (not given): the environment's (:mod:`cmsim.io.storage`)."""
    from .io.storage import parse_storage_options

    return None if text is None else parse_storage_options(text)


@cli.command(short_help="Generate a labelled dataset from a scenario file (resumable).")
@click.argument("scenario_file", metavar="SCENARIO")
@click.option("-o", "--output", required=True, help="Dataset directory, or an fsspec URL (s3://bucket/prefix).")
@_workers_option
@click.option("--scheduler", default=None, help="Address of a Dask scheduler to run the cases on.")
@click.option(
    "--collect",
    is_flag=True,
    help="With --scheduler: stream each shard's bytes back and write it here (a local -o the workers cannot see).",
)
@_storage_option
@click.option(
    "--force",
    is_flag=True,
    help="Recompute everything; replace a dataset of another scenario (removes only the dataset's own files).",
)
@click.option("--keep-going", is_flag=True, help="Report failed cases and go on with the others.")
@click.option(
    "--records-per-shard",
    type=int,
    default=None,
    help="Records per shard file (default: about 128 MiB each; keep it when resuming).",
)
@click.option("--max-records", type=int, default=None, help="Allow more records than 10^6 (the cost check).")
@click.option("--max-bytes", default=None, help="Allow more bytes on disk than 100 GiB, e.g. 500G (the cost check).")
def generate(scenario_file, output, max_bytes, **settings):
    """Records at 75 kHz, cases and features of every case of SCENARIO, written to a dataset directory."""
    # ``settings``: --workers, --scheduler, --force, --keep-going, --records-per-shard, --max-records, named
    # after the keyword arguments of cmsim.engine.runner.generate
    from .engine.cost import parse_bytes
    from .engine.scenario import load_scenario

    _check_count("--max-records", settings["max_records"])
    max_bytes = None if max_bytes is None else parse_bytes(max_bytes)

    _check_count("--workers", settings["workers"])
    _check_count("--records-per-shard", settings["records_per_shard"])
    settings["storage_options"] = _storage_options(settings["storage_options"])
    scenario = load_scenario(scenario_file)
    from .engine.runner import generate as run_generate

    result = run_generate(scenario, output, max_bytes=max_bytes, **settings)
    from .engine.case_run import omitted_features

    omitted = omitted_features(scenario)
    click.echo(
        f"{result.records} records in {result.shards} shards written to {result.path}"
        + (f" ({result.skipped_shards} shards already done)" if result.skipped_shards else "")
        + (f"; left out: {'; '.join(omitted.values())}" if omitted else "")
    )
    for f in result.failures:
        click.echo(f"failed: {f['record_id']} {json.dumps(f['params'], sort_keys=True)}: {f['error']}", err=True)


@cli.command(short_help="Counts by label and operating point, size and hash of a dataset.")
@click.argument("dataset")
@_json_option("Print as JSON.")
@_storage_option
def info(dataset, as_json, storage_options):
    """Summary of a dataset directory (checked against its manifest first, as every reading command does)."""
    from .engine.reader import load_dataset
    from .io.layout import owned_entries

    ds = load_dataset(dataset, storage_options=_storage_options(storage_options))
    cases = ds.cases
    size = sum((ds.path / rel).stat().st_size for rel in owned_entries(ds.path))
    summary = {
        "name": ds.manifest["name"],
        "records": len(cases),
        "channels": len(ds.channels),
        "samples_per_record": ds.samples_per_record,
        "sample_rate_hz": ds.sample_rate_hz,
        "size_bytes": size,
        "scenario_hash": ds.manifest["scenario_hash"],
        "by_fault_type": {str(k): int(v) for k, v in cases["fault_type"].value_counts().sort_index().items()},
        "by_split": {str(k): int(v) for k, v in cases["split"].value_counts().sort_index().items()},
        "by_operating_point": {
            f"{t:g} N m, {n:g} rpm": int(v) for (t, n), v in cases.groupby(["torque_nm", "speed_rpm"]).size().items()
        },
        "failures": len(ds.manifest["failures"]),
    }
    if as_json:
        _emit_json(summary)
        return
    click.echo(
        f"{summary['name']}: {summary['records']} records of {summary['channels']} channels x "
        f"{summary['samples_per_record']} samples at {summary['sample_rate_hz']:g} Hz, "
        f"{size / 2**20:.1f} MiB, scenario {summary['scenario_hash'][:12]}"
    )
    for key in ("by_fault_type", "by_split", "by_operating_point"):
        click.echo(key.replace("_", " ") + ": " + ", ".join(f"{k}: {v}" for k, v in summary[key].items()))


@cli.command(short_help="Check a dataset against everything its manifest promises; exit 1 if anything is wrong.")
@click.argument("dataset")
@_storage_option
def verify(dataset, storage_options):
    """Marker and foreign files, manifest schema, scenario hash, hashes and rows of every file, channels and
    sample rate of every shard, the same record ids everywhere, finite features and samples."""
    from .engine.verify import verify_dataset

    problems = verify_dataset(dataset, storage_options=_storage_options(storage_options))
    if problems:
        for p in problems:
            click.echo(f"cmsim: verify: {' '.join(p.split())}", err=True)
        return 1
    click.echo(f"{dataset}: ok")
    return 0


@cli.command(short_help="Rewrite the dataset card (README.md, Hugging Face format) and its split files.")
@click.argument("dataset")
@click.option("--license", "license_id", default=None, help="Licence identifier of the data (default: the card's).")
def card(dataset, license_id):
    """README.md with the YAML front matter of a Hugging Face datasets card (a features config split by the
    split column, a records config of the shards) and features-<split>.parquet; the dataset is checked first
    (stale split files aside, which this rewrites)."""
    from .engine.integrity import inspect_dataset
    from .io.card import card_problems, write_card

    if license_id is not None and (not license_id.strip() or not license_id.isprintable()):
        raise InputError("--license", f"{license_id!r} is not allowed; allowed: a licence identifier (cc-by-4.0)")
    found = inspect_dataset(dataset, decode_records=False)
    stale = set(card_problems(dataset, found.features)) if found.features is not None else set()
    problems = [p for p in found.problems if p not in stale]
    if problems:
        raise DamagedDataset(str(dataset), problems[0])
    written = write_card(dataset, found.manifest, found.features, license_id)
    click.echo(f"{', '.join(written)} written to {dataset}")


@cli.command(name="features", short_help="Recompute the features of a dataset from its records.")
@click.argument("dataset")
def features_cmd(dataset):
    """Recompute features.parquet (and the manifest) from the records and the dataset's scenario; a dataset
    that does not match its manifest is refused and left as it is."""
    from .engine.recompute import recompute_features
    from .io.storage import as_location

    n = recompute_features(dataset)
    click.echo(f"features of {n} records written to {as_location(dataset) / 'features.parquet'}")


@cli.command(short_help="Figures of a dataset: spectrum, harmonics, waterfall, orbit, resonance, envelope, features.")
@click.argument("dataset")
@click.option(
    "--kind",
    type=click.Choice(["spectrum", "harmonics", "waterfall", "orbit", "resonance", "envelope", "features"]),
    required=True,
)
@click.option("-o", "--output", required=True, help="PNG file (outside the dataset directory).")
@click.option(
    "--channel",
    default=None,
    help="Channel to draw (spectrum, harmonics, waterfall, envelope, features); default the first bearing's force "
    "along the line of action the dataset keeps (envelope, features: its first housing acceleration), else the "
    "other. orbit: the node (1b1; default the first node the dataset keeps the orbit of).",
)
@click.option(
    "--x",
    "x_axis",
    type=click.Choice(["orders", "hz"]),
    default="orders",
    show_default=True,
    help="Frequency axis of spectrum, waterfall and envelope: orders of each record's GMF (envelope: of its "
    "bearing's shaft), or Hz.",
)
@click.option(
    "--where", default=None, help='Only the records this pandas query on the cases keeps: "friction == 0.03".'
)
@click.option(
    "--group",
    default=None,
    help="One line (row, bar group) per: class (fault class), operating_point, or a column (torque_nm, friction); "
    "default per kind.",
)
@click.option("--feature", default=None, help="features: the feature drawn (<channel>__<Metric>, or a metric: RMS).")
def plot(dataset, kind, output, channel, x_axis, where, group, feature):
    """Figures of a dataset, each titled with its grouping, its records and what it averages.

    spectrum: the mean amplitude spectrum per group [unit of the channel] (seed figure 7 with one group per
    torque); harmonics: the first five GMF harmonics per group (figure 8); waterfall: one row per group in dB
    below the peak; orbit: a node's orbit per torque over the last revolutions, with its bearing's clearance;
    envelope: the envelope spectrum per fault class with the bearing's BPFO, BPFI, BSF and FTF marked;
    features: a feature against torque per fault class; resonance: DTE fluctuation RMS, dynamic factor and
    contact loss against GMF of a speed sweep, with the natural frequencies (mesh mode, its 1/2 and 1/3)
    marked."""
    from .engine.reader import load_dataset

    out = _check_plot_path(output, "-o")
    _outside_dataset("-o", output, dataset)
    ds = load_dataset(dataset)
    from .plots.dataset import plot_dataset

    plot_dataset(ds, kind, out, channel, x=x_axis, where=where, group=group, feature=feature)
    click.echo(f"plot written to {out}")


@cli.command(short_help="One self-contained HTML page describing a dataset: counts, figures, files and hashes.")
@click.argument("dataset")
@click.option("-o", "--output", required=True, help="HTML file (outside the dataset directory).")
@click.option(
    "--channel",
    default=None,
    help="Channel the figures draw; default the first housing acceleration with features.",
)
def report(dataset, output, channel):
    """Scenario (name, description, seed, the resolved scenario), records per class, operating point and
    split, example waveforms, spectra, envelope spectra and features against load per class, and every file
    with its size and SHA-256, in one HTML page with its figures embedded (no script, nothing loaded from
    elsewhere)."""
    from .report import write_report

    out = write_report(dataset, output, channel=channel, field="-o")
    click.echo(f"report written to {out}")


@cli.command(short_help="Export a dataset: one HDF5 file, MATLAB .mat files or WAV audio.")
@click.argument("dataset")
@click.option("--to", "fmt", type=click.Choice(["hdf5", "mat", "wav"]), default="hdf5", show_default=True)
@click.option(
    "-o",
    "--output",
    default=None,
    help="hdf5: output file (default: DATASET/<name>.h5, or DATASET/dataset.h5); mat, wav: a folder outside the "
    "dataset (required).",
)
@click.option(
    "--channel",
    "channels",
    multiple=True,
    help="mat: a channel to write (repeat; default all); wav: the one channel to write (default the first).",
)
def export(dataset, fmt, output, channels):
    """hdf5: one dataset per channel (records x samples, chunked and compressed), the labels under /cases and
    the features under /features, names MATLAB-safe (a name MATLAB refuses gets an x in front and underscores,
    its original in the attribute original_name); the default file is named after the dataset when its name is
    a plain file name, else dataset.h5; an export inside the dataset directory is listed in its
    .work/exports.json.

    mat: one MATLAB v7.3 .mat file per record (the channels as single columns, sample_rate_hz, the labels
    and features as scalars), for fileEnsembleDatastore. wav: one mono float WAV per record of one channel,
    divided by the channel's largest absolute value (index.csv states it). Both write a new folder whole or
    not at all, or replace an earlier export of cmsim."""
    from .engine.reader import load_dataset

    if fmt == "hdf5":
        from .engine.export import default_export_path, export_hdf5

        if channels:
            raise InputError("--channel", "applies to --to mat and --to wav only; hdf5 writes every channel")
        ds = load_dataset(dataset)
        if output is None and not isinstance(ds.path, Path):
            raise InputError("-o", f"'{dataset}' is on object storage; allowed: -o FILE, a local file to export to")
        out = Path(output) if output else default_export_path(ds.path, ds.manifest["name"])
        if out.parent != Path("") and not out.parent.is_dir():
            raise InputError("-o", f"folder '{out.parent}' does not exist")
        export_hdf5(ds, out)
        click.echo(f"{fmt} written to {out}")
        return
    from .engine.export_files import export_mat, export_wav

    if output is None:
        raise InputError("-o", f"--to {fmt} needs -o FOLDER, a folder outside the dataset")
    _outside_dataset("-o", output, dataset)
    ds = load_dataset(dataset)
    if fmt == "mat":
        out = export_mat(ds, output, list(channels) or None)
        click.echo(f"mat: {len(ds.checked_cases)} files written to {out}")
    else:
        if len(channels) > 1:
            raise InputError("--channel", f"--to wav writes one channel; got {len(channels)}")
        out, scale = export_wav(ds, output, channels[0] if channels else None)
        click.echo(f"wav: {len(ds.checked_cases)} files written to {out} (value = sample x {scale:.6g})")


@cli.command(short_help="Classify the faults of a dataset: held-out repeats, a held-out torque, held-out units.")
@click.argument("dataset")
@click.option(
    "--heldout-torque-nm", type=float, default=None, help="Torque left out of training (default: the middle)."
)
@click.option(
    "--heldout-unit",
    "heldout_units",
    type=int,
    multiple=True,
    help="Unit left out of training (repeat; default: the dataset's test units, or the last quarter).",
)
@_json_option("Print as JSON.")
def classify(dataset, heldout_torque_nm, heldout_units, as_json):
    """Random-forest accuracy on the last repeat of every point, on a torque never trained on, and on
    units (machines) never trained on."""
    import dataclasses

    from .engine.reader import load_dataset
    from .studies.classify import classify_faults

    result = classify_faults(
        load_dataset(dataset).features,
        heldout_torque_nm=heldout_torque_nm,
        heldout_units=tuple(heldout_units) if heldout_units else None,
    )
    if as_json:
        _emit_json(dataclasses.asdict(result))
        return
    click.echo(f"{len(result.classes)} classes ({', '.join(result.classes)}), chance {result.chance:.3f}")

    def line(what, accuracy, n_test, n_train, missing):
        if accuracy is None:
            click.echo(f"{what}: not available ({missing})")
        else:
            click.echo(f"{what}: accuracy {accuracy:.3f} ({n_test} records, trained on {n_train})")

    line(
        "held-out repeats",
        result.heldout_repeat_accuracy,
        result.n_test_repeat,
        result.n_train_repeat,
        "one repeat per point",
    )
    torque = (
        "held-out torque" if result.heldout_torque_nm is None else f"held-out torque {result.heldout_torque_nm:g} N m"
    )
    line(
        torque,
        result.heldout_torque_accuracy,
        result.n_test_torque,
        result.n_train_torque,
        "fewer than three torque levels",
    )
    if result.heldout_units:
        units = ", ".join(str(u) for u in result.heldout_units)
        line(f"held-out units ({units})", result.heldout_unit_accuracy, result.n_test_unit, result.n_train_unit, "")


#: the files ``cmsim thresholds -o`` writes (names and patterns)
_THRESHOLD_REPORT_FILES = (
    "levels.parquet",
    "rates.parquet",
    "gain.parquet",
    "false_alarms.parquet",
    "levels_*.png",
    "detection_heatmap.png",
    "harmonics_*.png",
)


def _outside_dataset(option: str, path: str | None, dataset: str) -> None:
    """Refuse an output path inside the dataset directory (it would become a foreign file there)."""
    if path is None:
        return
    import os

    target, root = Path(os.path.realpath(path)), Path(os.path.realpath(dataset))
    if target == root or root in target.parents:
        raise InputError(option, f"'{path}' is inside the dataset directory '{dataset}'; allowed: a path outside it")


@cli.command(short_help="Alarm levels per load from the healthy records of a dataset, and what they detect.")
@click.argument("dataset")
@click.option("--feature", "features", multiple=True, help="Feature column (repeat; default: all).")
@click.option("--by", default="torque_nm", show_default=True, help="Operating-point column that makes the bins.")
@click.option("--method", type=click.Choice(["sigma", "percentile", "extreme"]), default="sigma", show_default=True)
@click.option("--k", "k", type=float, default=3.0, show_default=True, help="sigma method: mean + k std.")
@click.option("--percentile", type=float, default=99.5, show_default=True, help="percentile and extreme methods.")
@click.option("--min-records", type=int, default=5, show_default=True, help="Healthy records a bin needs.")
@click.option(
    "-o",
    "--output",
    default=None,
    help="Report folder (outside the dataset directory): levels.parquet, rates.parquet, gain.parquet, "
    "false_alarms.parquet, PNGs.",
)
@click.option(
    "--holdout-fraction",
    type=float,
    default=None,
    help="Part of the healthy records (per load, whole groups of repeats) kept out of the levels to measure "
    "the false-alarm rates on, in (0, 1); default: none (in-sample rates only, biased low).",
)
@click.option("--holdout-seed", type=int, default=0, show_default=True, help="Seed of the held-out draw.")
def thresholds(dataset, features, by, method, k, percentile, min_records, output, holdout_fraction, holdout_seed):
    """Load-dependent alarm levels with confidence intervals, detection and false-alarm rates, and their
    gain over one load-independent level."""
    from .engine.reader import load_dataset
    from .io.report_folder import check_report_targets, record_report_files
    from .thresholds.figures import report_figures
    from .thresholds.report import threshold_study

    _outside_dataset("-o", output, dataset)
    if output:  # a file of the report's names that cmsim did not write is refused
        check_report_targets(output, _THRESHOLD_REPORT_FILES)
    table = load_dataset(dataset).features
    chosen = list(features) or None
    report = threshold_study(
        table,
        chosen,
        by=by,
        method=method,
        k=k,
        percentile=percentile,
        min_records=min_records,
        out_dir=output,
        figures=False,
        holdout=holdout_fraction,
        holdout_seed=holdout_seed,
    )
    if output:
        record_report_files(output, [*report.paths, *report_figures(table, report, Path(output), by=by)])
    levels = report.levels
    per_bin = levels[levels["bin"] != "all"]
    ok = int((per_bin["status"] == "ok").sum())
    click.echo(
        f"{levels['feature'].nunique()} features x {per_bin['bin'].nunique()} bins of {by}: {ok} levels set "
        f"({method}), {len(per_bin) - ok} bins without enough healthy records"
    )
    for status, n in per_bin.loc[per_bin["status"] != "ok", "status"].value_counts().items():
        click.echo(f"  {n} bins: {status}")
    _echo_false_alarms(report.false_alarms, report.heldout)
    gain = report.gain
    if len(gain):
        best = gain.dropna(subset=["gain"]).sort_values("gain", ascending=False).head(5)
        for _, row in best.iterrows():
            click.echo(
                f"  {row['feature']}, {row['fault_class']}: detection {row['detection_per_bin']:.2f} with "
                f"per-load levels vs {row['detection_single']:.2f} with one level "
                f"(false alarms {row['false_alarm_per_bin']:.3f} vs {row['false_alarm_single']:.3f}"
                + (
                    f" in-sample, {row['false_alarm_per_bin_heldout']:.3f} vs "
                    f"{row['false_alarm_single_heldout']:.3f} held out)"
                    if "false_alarm_per_bin_heldout" in row
                    else ")"
                )
            )
    if output:
        click.echo(f"report written to {output}")


def _echo_false_alarms(table, heldout) -> None:
    """False alarms over every feature, per kind of level: in-sample and, with a holdout, held out."""
    if table is None or not len(table):
        return
    rows = table[table["bin"] == "all"]
    if heldout is not None:
        first = rows[rows["level_kind"] == "single"].iloc[0]
        click.echo(
            f"false alarms: levels from {int(first['n_healthy'])} healthy records, "
            f"{int(first['n_healthy_heldout'])} held out ({first['feature']})"
        )
    for kind, name in (("per-bin", "per-load levels"), ("single", "one level")):
        part = rows[rows["level_kind"] == kind].dropna(subset=["n_false_alarms"])
        if not len(part):
            continue
        n, fa = int(part["n_healthy"].sum()), int(part["n_false_alarms"].sum())
        text = f"  {name}: in-sample {fa}/{n} = {fa / n if n else float('nan'):.4f}"
        if "n_false_alarms_heldout" in part:
            n2, fa2 = int(part["n_healthy_heldout"].sum()), int(part["n_false_alarms_heldout"].fillna(0).sum())
            worst = part.sort_values("false_alarm_rate_heldout", ascending=False).iloc[0]
            text += (
                f", held out {fa2}/{n2} = {fa2 / n2 if n2 else float('nan'):.4f} "
                f"(highest: {worst['feature']} {worst['false_alarm_rate_heldout']:.4f})"
            )
        click.echo(text + " (record x feature pairs above the level)")


@cli.command(short_help="Health-indicator metrics and a baseline RUL model on a run-to-failure dataset.")
@click.argument("dataset")
@click.option("--feature", "features", multiple=True, help="Feature column (repeat; default: all).")
@click.option(
    "--life",
    type=click.Choice(["life_hours", "life_cycles"]),
    default="life_hours",
    show_default=True,
    help="The life the units' series run on (the true RUL: rul_hours or rul_cycles).",
)
@click.option("--alpha", type=float, default=0.2, show_default=True, help="Alpha-lambda cone: +- alpha x true RUL.")
@click.option(
    "-o",
    "--output",
    default=None,
    help="Report folder (outside the dataset directory): metrics.parquet, rul.parquet, trajectories.png, rul.png.",
)
@click.option(
    "--smooth",
    type=int,
    default=1,
    show_default=True,
    help="Trailing moving average over this many inspections before the metrics (1: none).",
)
@_json_option("Print as JSON.")
def prognostics(dataset, features, life, alpha, output, smooth, as_json):
    """Monotonicity, prognosability and trendability of every feature over the units (Coble & Hines
    2009), ranked by their sum; then the exponential degradation model fitted online on the best (or
    given) feature, one unit left out at a time: its RMSE and alpha-lambda accuracy."""
    from .engine.reader import load_dataset
    from .studies.prognostics import LIFE_UNITS, prognostics_study
    from .studies.prognostics_figures import check_prognostics_folder, write_prognostics_report

    _outside_dataset("-o", output, dataset)
    if output:
        check_prognostics_folder(output)
    report = prognostics_study(
        load_dataset(dataset).features, list(features) or None, life=life, alpha=alpha, smooth=smooth
    )
    if output:
        write_prognostics_report(report, output)
    rul, metrics = report.rul, report.metrics
    ranked = metrics[~metrics["constant"]]
    if as_json:

        def number(v):  # JSON has no NaN or infinity: null
            return float(v) if isinstance(v, float) and v == v and abs(v) != float("inf") else None

        _emit_json(
            {
                "life": life,
                "units": int(metrics["n_units"].iloc[0]),
                "metrics": [
                    {"feature": row["feature"]}
                    | {k: number(row[k]) for k in ("monotonicity", "prognosability", "trendability", "fitness")}
                    for row in ranked.to_dict("records")
                ],
                "constant_features": metrics.loc[metrics["constant"], "feature"].tolist(),
                "rul": {
                    "feature": rul.feature,
                    "direction": rul.direction,
                    "rmse": number(rul.rmse),
                    "predictions": rul.n_predictions,
                    "alpha": rul.alpha,
                    "alpha_lambda": {f"{k:g}": number(v) for k, v in rul.alpha_lambda.items()},
                    "accuracy": number(rul.accuracy),
                },
                "output": output,
            }
        )
        return
    unit = LIFE_UNITS[life]
    click.echo(
        f"{len(ranked)} feature{'s' if len(ranked) > 1 else ''} over {int(metrics['n_units'].iloc[0])} units "
        f"run to failure ({life}), "
        "by fitness = monotonicity + prognosability + trendability:"
    )
    shown = ranked.head(20)
    width = max(len(f) for f in shown["feature"])
    for _, row in shown.iterrows():
        click.echo(
            f"  {row['feature']:<{width}}  monotonicity {row['monotonicity']:.3f}  prognosability "
            f"{row['prognosability']:.3f}  trendability {row['trendability']:.3f}  fitness {row['fitness']:.3f}"
        )
    if len(ranked) > len(shown):
        click.echo(f"  and {len(ranked) - len(shown)} more")
    flat = int(metrics["constant"].sum())
    if flat:
        click.echo(f"  {flat} feature{'s' if flat > 1 else ''} constant over life left out")
    lambdas = ", ".join(f"{k:g}: {v:.2f}" for k, v in rul.alpha_lambda.items())
    made = rul.table[(rul.table["true_rul"] > 0) & rul.table["predicted_rul"].notna()]
    endless = int((made["predicted_rul"] == float("inf")).sum())
    never = f" ({endless} more where the fitted curve never reaches the threshold)" if endless else ""
    click.echo(
        f"RUL model (exponential degradation, leave one unit out) on {rul.feature}: RMSE {rul.rmse:.4g} {unit} "
        f"over {rul.n_predictions} predictions{never}; alpha-lambda accuracy (alpha {rul.alpha:g}) {lambdas}; "
        f"{rul.accuracy:.2f} of all predictions within the cone"
    )
    if output:
        click.echo(f"report written to {output}")


@cli.command(short_help="Reproduce the seed paper's sections 4 and 5: figures 3-8 and a report.")
@click.option("-o", "--output", required=True, help="Report folder (created if missing).")
@click.option(
    "--torque-nm", "torques", type=float, multiple=True, help="Torque of the sweep [N m]; repeat (default 10-100)."
)
@_field_option("--duration-s", float, "Recorded duration per run [s].", _PAPER)
@_settle_option(_PAPER)
@_workers_option
def paper(output, torques, duration_s, settle_s, workers):
    """DTE with the right and the wrong mesh table (figure 3), orbits against torque and friction
    (figures 4, 5), per-pair mesh forces (6), bearing-force spectra and GMF harmonics against torque
    (7, 8), with report.md and report.json holding the numbers."""
    import os
    import time

    from .studies.paper import PaperOptions, paper_study
    from .studies.paper_report import check_report_folder, write_paper_report

    _check_count("--workers", workers)
    folder = check_report_folder(output)
    chosen = {"torques_nm": torques} if torques else {}
    try:
        options = PaperOptions(
            duration_s=duration_s, settle_s=settle_s, workers=workers or os.cpu_count() or 1, **chosen
        )
    except InputError as exc:
        names = {"torques_nm": "--torque-nm", "duration_s": "--duration-s", "settle_s": "--settle-s"}
        base = exc.field.split("[")[0]
        raise InputError(names.get(base, base) + exc.field[len(base) :], exc.reason) from None
    wall = time.perf_counter()
    bar = None
    if sys.stderr.isatty():
        bar = click.progressbar(length=1, label="paper", file=sys.stderr, show_pos=True)
        bar.__enter__()

    def progress(done, total, label):
        if bar is not None:
            bar.length = total
            bar.update(done - bar.pos)

    try:
        study = paper_study(options, progress=progress)
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
    paths = write_paper_report(study, folder)
    click.echo(
        f"{len({r.spec for r in study.runs.values()})} runs in {time.perf_counter() - wall:.1f} s; "
        f"{len(paths)} files written to {folder}"
    )


@cli.command(short_help="Benchmarks: speed and memory figures of the pipeline.")
@_json_option()
@click.option(
    "--only",
    multiple=True,
    type=click.Choice(["mesh table", "fe compliance", "dynamics", "datasets", "fault library"]),
    help="Run this benchmark only (repeat; default: all).",
)
def bench(as_json, only):
    """Measure the speed of the mesh-table build (cold and cached) on the paper's transmission, the
    dynamics kernel, dataset generation (warm, and the shortened fault library with cold tables on 1 and
    2 workers) and the driver's memory. On a terminal each benchmark's start and time go to stderr."""
    import time

    from .bench import run_benchmarks

    started = [time.perf_counter(), time.perf_counter(), ""]

    def stage(index: int, count: int, name: str) -> None:
        if not sys.stderr.isatty():
            return
        now = time.perf_counter()
        took = f" ({started[2]} took {now - started[1]:.0f} s)" if index else ""
        started[1:] = [now, name]
        if index < count:
            click.echo(f"[{index + 1}/{count}] {name}{took}", err=True)
        else:
            click.echo(f"benchmarks done in {now - started[0]:.0f} s{took}", err=True)

    figures = run_benchmarks(progress=None if as_json else click.echo, only=only or None, stage=stage)
    if as_json:
        _emit_json(figures)


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


@cli.group(short_help="What the mesh-table and FE caches hold, and a safe clear.")
def cache():
    """The disk cache of mesh and compliance tables (mesh_tables/) and FE influence tensors (influence/), in
    $CMSIM_CACHE_DIR or ~/.cache/cmsim. The compiled kernels (numba/) are not part of it."""


def _cache_folder() -> Path:
    from .io.table_cache import cache_dir

    folder = cache_dir()
    if folder is None:
        raise InputError("CMSIM_CACHE_DIR", "is set empty, so the cache is off; allowed: unset it or name a folder")
    return folder


def _days(seconds: float) -> float:
    return seconds / 86400.0


@cache.command("info", short_help="Entries, size and age of each part of the cache.")
@_json_option("Print one JSON object to stdout.")
def cache_info(as_json):
    """Per part: the entries, their total size and the ages of the oldest and newest (days since written),
    and any temporaries left by interrupted writes."""
    import time

    from .io.table_cache import CACHE_KINDS, cache_entries

    folder = _cache_folder()
    now = time.time()
    entries = cache_entries(folder)
    parts = {}
    for kind in CACHE_KINDS:
        mine = [e for e in entries if e.kind == kind and not e.temporary]
        temps = [e for e in entries if e.kind == kind and e.temporary]
        parts[kind] = {
            "entries": len(mine),
            "size_bytes": sum(e.size_bytes for e in mine),
            "oldest_days": round(_days(now - min(e.mtime_s for e in mine)), 3) if mine else None,
            "newest_days": round(_days(now - max(e.mtime_s for e in mine)), 3) if mine else None,
            "temporaries": len(temps),
        }
    if as_json:
        click.echo(json.dumps({"folder": str(folder), "parts": parts}, indent=2))
        return
    click.echo(f"cache folder: {folder}")
    for kind, p in parts.items():
        age = f", {p['oldest_days']:.1f} to {p['newest_days']:.1f} days old" if p["entries"] else ""
        temps = f", {p['temporaries']} temporaries of interrupted writes" if p["temporaries"] else ""
        click.echo(f"  {kind}: {p['entries']} entries, {p['size_bytes'] / 1e6:.1f} MB{age}{temps}")


@cache.command("clear", short_help="Remove cache entries (all, or those older than some days).")
@click.option(
    "--older-than",
    "older_than_days",
    type=float,
    default=None,
    metavar="DAYS",
    help="Only entries written more than DAYS ago.",
)
def cache_clear(older_than_days):
    """Removes only the files the cache wrote (<hash>.npz in mesh_tables/ and influence/, and temporaries of
    interrupted writes older than an hour); a run reading the cache meanwhile recomputes what it misses."""
    import math

    from .io.table_cache import clear_cache

    if older_than_days is not None and not (math.isfinite(older_than_days) and older_than_days >= 0):
        raise InputError("--older-than", f"{older_than_days:g} is no age; allowed: a number of days >= 0")
    folder = _cache_folder()
    removed = clear_cache(folder, older_than_s=None if older_than_days is None else older_than_days * 86400.0)
    size = sum(e.size_bytes for e in removed)
    click.echo(f"removed {len(removed)} files ({size / 1e6:.1f} MB) from {folder}")


def run(argv: list[str] | None = None) -> int:
    """Run the command line on ``argv`` and return the exit code (no ``sys.exit``).

    Every outcome is one line on stderr at most: 2 for bad input, 1 for a failing environment or a
    damaged dataset, 130 for an interrupt, and 1 for anything unexpected (an internal error, whose
    traceback ``CMSIM_TRACEBACK=1`` shows).
    """
    try:
        rv = cli.main(args=argv, prog_name="cmsim", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except (click.exceptions.Abort, KeyboardInterrupt):
        click.echo("cmsim: aborted", err=True)
        return 130
    except click.ClickException as exc:
        click.echo(f"cmsim: error: {_one_line(exc.format_message())}", err=True)
        return 2
    except InputError as exc:
        click.echo(f"cmsim: error: {_one_line(exc)}", err=True)
        return 2
    except (EnvironmentFailure, DamagedDataset) as exc:
        click.echo(f"cmsim: error: {_one_line(exc)}", err=True)
        return 1
    except Exception as exc:  # noqa: BLE001  (a bug: one line, not a traceback)
        if os.environ.get("CMSIM_TRACEBACK") == "1":
            traceback.print_exc(file=sys.stderr)
        click.echo(
            f"cmsim: internal error: {type(exc).__name__}: {_one_line(exc)} "
            "(set CMSIM_TRACEBACK=1 to see the traceback)",
            err=True,
        )
        return 1
    return rv if isinstance(rv, int) else 0


def main() -> None:
    """Entry point of the ``cmsim`` console script."""
    sys.exit(run())
