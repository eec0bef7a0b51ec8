"""`flapdyn sweep [FLYER] --grid F=.. | --zip F=.. | --random F=.. --samples N [--seed S]
[--set F=VALUE] [--trim ..] [--trim-for ..] [--level averaged|full] [--floquet-steps N] --out DIR.zarr
[--netcdf FILE.nc] [--plot FILE.png] [--html FILE.html] [--chunk N] [--workers N] [--scheduler ADDRESS] [--overwrite] [--no-progress]
[--json] [--list-fields]`: a parameter study of any numeric flyer field on dask.distributed,
written incrementally to Zarr (studies.sweep.runner); the same command again resumes an
interrupted study.

Wiring (in cli.py): ``sweep_command.add_parser(sub)`` in build_parser and
``"sweep": sweep_command.run`` in the dispatch. Bad values raise flapdyn.errors.InputError (field
named after the flag), which the main CLI prints as one line with exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from flapdyn.interfaces.arguments import FIELD_FLAGS, add_old_name, finite_or_null, require_extra
from flapdyn.interfaces.flyer_options import add_flyer_arguments, overrides_from
from flapdyn.interfaces.outputs import prepare_folder, prepare_output, write_output

DEFAULT_STEPS = 200        # analysis.floquet.STEPS_PER_PERIOD, kept here so --help imports no NumPy
LEVELS = ("averaged", "full")

EPILOG = """designs (one kind per study; each option repeatable, one per swept field):
  --grid F=START:STOP:NUM | F=v1,v2,...    product of the value lists (first field varies slowest)
  --zip  F=START:STOP:NUM | F=v1,v2,...    equal-length lists taken side by side
  --random F=uniform:LOW:HIGH | F=normal:MEAN:SD:LOW:HIGH   with --samples N [--seed S] (default 0)

examples:
  flapdyn sweep --grid kinematics.frequency=20:40:21 --level averaged --out freq.zarr
  flapdyn sweep --grid kinematics.frequency=26,50,100 --grid body.hinge_chord_fraction=0.1,0.3,0.6,0.9 \\
      --trim sftc --trim-for amplitude --set kinematics.stroke.waveform=triangular --out fig3.zarr
  flapdyn sweep --random body.mass=normal:0.0016:0.0002:0.001:0.0025 --samples 100000 --out mc.zarr
  flapdyn sweep --list-fields
Interrupted? Run the same command again: finished chunks are kept. Results: xarray.open_zarr(DIR) or
flapdyn.studies.sweep.runner.open_sweep(DIR); docs/sweeps.md."""


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the `sweep` subcommand (with the subparsers' own parser_class) and return it."""
    s = subparsers.add_parser(
        "sweep", help="parameter study (grid, zipped lists, Monte-Carlo) on dask.distributed, saved as Zarr",
        description="Evaluate a flyer at many points of a design over its numeric fields: trim, cycle-averaged\n"
                    "derivatives, direct averaging and (--level full) second-order averaging, Floquet of the\n"
                    "linear system about hover and of the true periodic orbit, and the verdict. Points run in\n"
                    "vectorized chunks on a dask LocalCluster (or --scheduler); the results go to a Zarr store\n"
                    "chunk by chunk, and the same command resumes an interrupted study.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("flyer", nargs="?", default="hawkmoth", help="species name (see `flapdyn species`) or a .toml path "
                   "(default: hawkmoth)")
    s.add_argument("--grid", action="append", default=[], metavar="F=VALUES",
                   help="grid values of field F: START:STOP:NUM (linspace) or v1,v2,...")
    s.add_argument("--zip", action="append", default=[], metavar="F=VALUES", help="zipped list of field F")
    s.add_argument("--random", action="append", default=[], metavar="F=DIST",
                   help="random draws of field F: uniform:LOW:HIGH or normal:MEAN:SD:LOW:HIGH (truncated)")
    s.add_argument("--samples", type=int, metavar="N", help="number of random points (with --random)")
    s.add_argument("--seed", type=int, metavar="S", help="seed of the random draws (default 0)")
    s.add_argument("--set", action="append", default=[], metavar="F=VALUE",
                   help="fix a flyer field for the whole study (numbers or words, e.g. "
                        "kinematics.stroke.waveform=triangular)")
    s.add_argument("--trim", choices=("sftc", "aftc", "none"),
                   help="trim at every point: sftc, aftc or none (default: the flyer file's)")
    s.add_argument("--trim-for", metavar="VARS",
                   help="sftc: alpha | amplitude | frequency; aftc: three of alpha_d,alpha_u,amplitude,offset,frequency")
    s.add_argument("--level", choices=LEVELS, default="full",
                   help="averaged: trim, derivatives, direct averaging (fast); full: also second-order averaging and "
                        "both Floquet analyses (default)")
    s.add_argument("--loads", metavar="NAME", help="load model at every point (`flapdyn loads`; the same as --set "
                   "aero.model=NAME; its parameters sweep as aero.NAME.PARAMETER)")
    s.add_argument("--aero", choices=("linearized", "full"), default="linearized",
                   help="loads of the time-periodic system: the model linearized at the trim state (default) or full")
    s.add_argument("--floquet-steps", type=int, default=DEFAULT_STEPS, metavar="N",
                   help=f"RK4 steps per period Floquet starts from (even, 20 to 3200; default {DEFAULT_STEPS})")
    add_old_name(s, "--steps", "--floquet-steps")
    s.add_argument("--out", metavar="DIR.zarr", help="Zarr folder for the results (required)")
    s.add_argument("--netcdf", metavar="FILE.nc", help="also write the finished study to NetCDF")
    s.add_argument("--plot", metavar="FILE.png|pdf", help="root locus (grid) or parameter locus (zip, random) of the "
                   "direct-averaging eigenvalues along the first swept parameter")
    s.add_argument("--html", metavar="FILE.html",
                   help="write a summary page of the study as one self-contained HTML file (design, status, "
                        "stable fractions, the --plot figure embedded, the command and version that made it)")
    s.add_argument("--chunk", type=int, metavar="N",
                   help="points per task (default 1024 for --level averaged, 64 for full, fewer where a study "
                        "would give under 4 tasks per worker)")
    s.add_argument("--workers", type=int, metavar="N",
                   help="worker processes of the local cluster (default: one per CPU); with --scheduler: wait for N")
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing dask cluster (e.g. tcp://10.0.0.5:8786; default: $DASK_SCHEDULER_ADDRESS, "
                        "else a local cluster)")
    s.add_argument("--overwrite", action="store_true", help="replace an existing store (computing it again) instead "
                   "of resuming it, and existing --netcdf, --plot and --html files")
    s.add_argument("--no-progress", action="store_true", help="no progress bar (there is none when stderr is not a "
                   "terminal)")
    s.add_argument("--json", action="store_true", help="print one JSON object (the summary) instead of the table")
    s.add_argument("--list-fields", action="store_true", help="list the fields a study can vary and exit")
    add_flyer_arguments(s)          # --mass X and the like: the same as --set body.mass=X
    return s


def _pairs(specs, flag: str) -> dict:
    from flapdyn.errors import InputError

    out = {}
    for spec in specs:
        name, eq, text = spec.partition("=")
        name, text = name.strip(), text.strip()
        if not eq or not name or not text:
            raise InputError(flag, spec, "write FIELD=VALUE, e.g. kinematics.stroke.waveform=triangular")
        if name in out:
            raise InputError(f"{flag} {name}", spec, "given twice")
        try:
            value = float(text)
        except ValueError:
            value = text
        out[name] = value
    return out


def _check_args(args) -> None:
    from flapdyn.errors import InputError

    if args.out is None:
        raise InputError("--out", None, "give the Zarr folder for the results, e.g. --out study.zarr")
    out = args.out.rstrip("/\\")
    if not out.lower().endswith(".zarr"):
        raise InputError("--out", args.out, "the folder name must end in .zarr")
    prepare_folder(out, "--out", create=False)      # writable (the store itself checks what is in it)
    args.netcdf = prepare_output(args.netcdf, "--netcdf", (".nc",), overwrite=args.overwrite)
    args.plot = prepare_output(args.plot, "--plot", (".png", ".pdf"), overwrite=args.overwrite)
    args.html = prepare_output(args.html, "--html", (".html", ".htm"), overwrite=args.overwrite)
    if args.chunk is not None and not 1 <= args.chunk <= 10**6:
        raise InputError("--chunk", args.chunk, "allowed: an integer in [1, 1000000]")
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers", args.workers, "allowed: an integer >= 1")
    if args.trim == "none" and args.trim_for is not None:
        raise InputError("--trim-for", args.trim_for, "--trim none solves for nothing; drop --trim-for")


def design_from_specs(grid=(), zip=(), random=(), samples=None, seed=None):
    """One design from the command-line lists (exactly one of --grid, --zip, --random), each error
    naming its flag."""
    from flapdyn.errors import InputError
    from flapdyn.studies.sweep.design import parse_grid, parse_random, parse_zip

    given = [(flag, specs) for flag, specs in (("--grid", grid), ("--zip", zip), ("--random", random)) if specs]
    if not given:
        raise InputError("design", "none", "give --grid, --zip or --random (each FIELD=VALUES, repeatable)")
    if len(given) > 1:
        raise InputError("design", " and ".join(f for f, _ in given), "use one kind of design per study: --grid, "
                         "--zip or --random")
    flag, specs = given[0]
    if flag != "--random" and (samples is not None or seed is not None):
        raise InputError("--samples" if samples is not None else "--seed", samples if samples is not None else seed,
                         "only for --random designs")
    if flag == "--grid":
        return parse_grid(specs, flag)
    if flag == "--zip":
        return parse_zip(specs, flag)
    if samples is None:
        raise InputError("--samples", None, "a random design needs the number of points, e.g. --samples 1000")
    return parse_random(specs, samples, seed, flag)


def design_ranges(design) -> dict:
    """Swept parameter -> (smallest, largest) value the design gives it."""
    if hasattr(design, "distributions"):
        return {k: (d.low, d.high) for k, d in design.distributions.items()}
    out = {}
    for name, values in design._lists().items():
        lo, hi = (values.min(), values.max()) if hasattr(values, "min") and not isinstance(values, list) else \
            (min(values), max(values))
        out[name] = (float(lo), float(hi))
    return out


def check_design_values(design, flag: str) -> None:
    """Refuse a design that gives a flyer field a value outside its range (the schema's bounds and
    physical limits) up front, as --set with that value is refused, instead of marking every such
    point "invalid input". Fields checked together with others (the pitch inertia against the
    mass) are still checked point by point."""
    from flapdyn.errors import InputError
    from flapdyn.models import flyer_schema

    for name, (lo, hi) in design_ranges(design).items():
        for key in flyer_schema.ALIASES.get(name, (name,)):
            if key not in flyer_schema.FIELDS:
                continue            # a load-model parameter: its model checks it per point
            for value in (lo, hi):
                try:
                    flyer_schema.check_field(key, value)
                except InputError as exc:
                    raise InputError(f"{flag} {name}", exc.value, exc.allowed) from None


def _template(args, design):
    from flapdyn.errors import InputError
    from flapdyn.studies.sweep.points import ALIASES, FlyerTemplate

    overrides = {}
    for name, value in _pairs(args.set, "--set").items():
        for key in ALIASES.get(name, (name,)):
            overrides[key] = value
    flagged, _ = overrides_from(args)          # --mass and the like fix a field like --set
    flagged.pop("aero.model", None)             # --loads: below
    for key, value in flagged.items():
        if key in overrides and overrides[key] != value:
            raise InputError(f"--set {key}", overrides[key], f"{FIELD_FLAGS[key]} = {value:g} sets it too; drop one")
        overrides[key] = value
    if args.loads is not None:
        if overrides.get("aero.model", args.loads) != args.loads:
            raise InputError("--loads", args.loads, f"--set aero.model={overrides['aero.model']} names another model; "
                             "drop one of them")
        overrides["aero.model"] = args.loads
    swept = {key for p in design.parameters for key in ALIASES.get(p, (p,))}
    clash = sorted(swept.intersection(overrides))
    if clash:
        raise InputError(f"--set {clash[0]}", overrides[clash[0]], "this field is swept by the design; drop one of them")
    try:
        return FlyerTemplate(args.flyer, overrides)
    except InputError as exc:
        if exc.field in overrides:
            raise InputError(f"--set {exc.field}", exc.value, exc.allowed) from None
        raise


def _check_trim(template, options) -> None:
    """Refuse trim options no point can use (unknown --trim-for names, wrong count) before starting."""
    from flapdyn.errors import InputError
    from flapdyn.studies.trim import trim

    try:
        trim(template.base, options.trim, options.trim_for, sensitivity=False)
    except InputError as exc:
        if exc.field in ("analysis.trim", "analysis.trim_for"):
            raise
    except (ArithmeticError, ValueError):      # the base flyer's own numerical trouble is a point's business
        pass


def run(args) -> int:
    from flapdyn.errors import InputError

    if args.list_fields:
        return _list_fields(args)
    _check_args(args)
    require_extra("sweep", "flapdyn sweep")
    from flapdyn.studies.sweep.outputs import SweepOptions

    design = design_from_specs(grid=args.grid, zip=args.zip, random=args.random, samples=args.samples, seed=args.seed)
    check_design_values(design, "--grid" if args.grid else "--zip" if args.zip else "--random")
    template = _template(args, design)
    if template.note:                       # a surrogate: only at the kinematics it was made at
        if args.trim not in (None, "none") or args.trim_for is not None:
            raise InputError("--trim", args.trim or args.trim_for, "the load model holds only at the kinematics it was "
                             "made at, which a trim would change: drop the trim options (it runs --trim none)")
        args.trim = "none"
    options = SweepOptions(trim=args.trim, trim_for=args.trim_for, level=args.level, floquet_steps=args.floquet_steps,
                           aero=args.aero)
    _check_trim(template, options)
    from flapdyn.aero.registry import load_model
    from flapdyn.studies.sweep.runner import run_sweep, to_netcdf

    try:
        summary = run_sweep(template, design, options, args.out.rstrip("/\\"), chunk_size=args.chunk,
                            scheduler=args.scheduler, workers=args.workers,
                            progress=not args.no_progress and sys.stderr.isatty(),
                            overwrite=args.overwrite, netcdf=args.netcdf)
    except KeyboardInterrupt:
        out = Path(args.out)
        kept = out.is_dir() and any(not p.name.startswith(".flapdyn-lock") for p in out.iterdir())
        print("flapdyn sweep: interrupted; " + (f"the finished chunks are in {args.out}: run the same command again "
                                                "to resume" if kept else "no point was computed; no store was left"),
              file=sys.stderr)
        return 130
    except InputError as exc:
        if exc.field == "store":
            raise InputError("--out", exc.value, exc.allowed.replace("pass overwrite=True", "pass --overwrite")) from None
        raise
    out = summary.as_dict()
    out["netcdf"] = None
    if args.netcdf is not None:     # the store holds the results: a failed export loses nothing
        out["netcdf"] = str(write_output(args.netcdf, lambda tmp: to_netcdf(summary.store, tmp), "--netcdf"))
    figure = figure_note = None
    if args.plot is not None or args.html is not None:
        from flapdyn.interfaces.plots import save_figure
        from flapdyn.interfaces.study_plots import figure_for_sweep
        from flapdyn.studies.sweep.runner import open_sweep

        try:
            figure = figure_for_sweep(open_sweep(summary.store).load())
        except InputError as exc:
            if args.plot is not None:
                raise
            figure_note = f"no root locus: {exc.allowed}"      # the HTML page goes on without it
    if args.plot is not None:
        out["figure"] = str(write_output(args.plot, lambda tmp: save_figure(figure, tmp), "--plot"))
    out["options"] = {"trim": args.trim, "trim_for": list(options.trim_for) if options.trim_for else None,
                      "level": args.level, "floquet_steps": args.floquet_steps, "aero": args.aero}
    model = load_model(template.base)
    out["loads"] = model.describe()
    if args.html is not None:
        from flapdyn.interfaces.html_report import sweep_html, write_html

        out["html"] = str(args.html)
        page = sweep_html(out, render(out).splitlines(), flyer=template.base, model=model, figure=figure,
                          ranges=design_ranges(design), argv=getattr(args, "argv", None), note=figure_note)
        write_html(args.html, page)
    elif figure is not None:
        from flapdyn.interfaces.plots import lazy_pyplot

        lazy_pyplot().close(figure)
    if args.json:
        print(json.dumps(finite_or_null(out), indent=2))
    else:
        sys.stdout.write(render(out))
    return 0


def _list_fields(args) -> int:
    from flapdyn.studies.sweep.points import ALIASES, FlyerTemplate, sweepable_fields

    template = FlyerTemplate(args.flyer)
    rows = [(name, template.base_value(name)) for name in sweepable_fields()]
    if args.json:
        print(json.dumps(finite_or_null({"flyer": template.name, "fields": {n: v for n, v in rows},
                                         "aliases": {k: list(v) for k, v in ALIASES.items()}}), indent=2))
        return 0
    width = max(len(n) for n, _ in rows)
    print(f"Fields a study can vary (--grid, --zip, --random, --set), with the values of {template.name}:")
    for name, value in rows:
        alias = f"   (sets {', '.join(ALIASES[name])})" if name in ALIASES else ""
        shown = "-" if not math.isfinite(value) else f"{value:.6g}"
        print(f"  {name:<{width}}  {shown:>12}{alias}")
    return 0


def _f(x, fmt=".3g") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def render(s: dict) -> str:
    from_store = "resumed" if s["resumed"] else "new"
    lines = [f"flapdyn sweep: {s['flyer']}, {s['design']}",
             f"  level {s['level']}; trim {s['options']['trim'] or 'from the flyer file'}"
             + (f" for {','.join(s['options']['trim_for'])}" if s["options"]["trim_for"] else "")
             + f"; loads {s['loads']['model']} ({s['options']['aero']})",
             f"  store      {s['store']} ({from_store}; {'complete' if s['complete'] else 'NOT complete'}: "
             f"{s['done']} of {s['points']} points, {s['chunks']} chunk{'s' if s['chunks'] != 1 else ''} of "
             f"{s['chunk_size']})"]
    if s["computed"]:
        lines.append(f"  this run   {s['computed']} points in {s['compute_s']:.3g} s on {s['workers']} worker"
                     f"{'s' if s['workers'] != 1 else ''}: {_f(s['points_per_second'], '.4g')} points/s "
                     f"(cluster start {s['startup_s']:.2g} s, whole run {s['elapsed_s']:.3g} s)")
    else:
        lines.append("  this run   nothing to compute")
    failed = s["failed"]
    lines.append(f"  status     ok {s['ok']} | " + " | ".join(f"{k} {v}" for k, v in failed.items())
                 + (f" | not computed {s['points'] - s['done']}" if s["points"] != s["done"] else ""))
    if s["stable_fraction"]:
        labels = {"direct": "direct averaging", "second": "second-order averaging",
                  "floquet_hover": "Floquet about hover", "floquet_orbit": "Floquet of the orbit (trusted)"}
        lines.append("  stable     (fraction of the ok points)")
        for k, v in s["stable_fraction"].items():
            lines.append(f"    {labels.get(k, k):<32} {_f(v, '.3f')}")
    if s["failure_examples"]:
        lines.append("  failed points, first ones:")
        for e in s["failure_examples"]:
            params = ", ".join(f"{k} {v:.6g}" for k, v in e.items() if k not in ("point", "status", "reason"))
            lines.append(f"    #{e['point']} ({params}): {e['reason']}")
    for note in s["notes"]:
        lines.append(f"  note: {note}")
    if s.get("netcdf"):
        lines.append(f"  netcdf     {s['netcdf']}")
    if s.get("figure"):
        lines.append(f"  figure     {s['figure']}")
    if s.get("html"):
        lines.append(f"  report     {s['html']}")
    lines.append(f"  open with  xarray.open_zarr({s['store']!r}) or "
                 f"flapdyn.studies.sweep.runner.open_sweep({s['store']!r})")
    return "\n".join(lines) + "\n"
