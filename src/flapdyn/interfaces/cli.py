"""Command line: `flapdyn analyze` (trim, derivatives, averaging and Floquet), `flapdyn simulate`,
`flapdyn budget`, `flapdyn kapitza`, `flapdyn sweep` (parameter studies on dask), `flapdyn study`
(the published studies), `flapdyn static` (forward-flight quasi-static pitch stability),
`flapdyn species`, `flapdyn loads`, `flapdyn bench`.

User mistakes print one line `flapdyn: error: ...` and exit with code 2, never a traceback.
Heavy modules are imported inside the commands so that `flapdyn --help` stays instant.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings

import flapdyn
from flapdyn.interfaces import (budget_command, kapitza_command, loads_command, markers_command, simulate_command,
                                rig_command, static_command, study_command, surrogate_command, sweep_command)
from flapdyn.interfaces.arguments import OneLineParser, UsageError, add_old_name, error_line, finite_or_null
from flapdyn.interfaces.flyer_options import add_flyer_arguments, prepare_flyer, raise_trim_failure



def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="flapdyn", description="Flight dynamics and stability of flapping flyers at hover and in "
                                                   "forward flight.")
    p.add_argument("--version", action="version", version=f"flapdyn {flapdyn.__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)

    a = sub.add_parser("analyze", help="trim, stability derivatives and averaged eigen-analysis of a flyer",
                       description="Trim the flyer (at hover or at --speed), compute its stability derivatives "
                                   "(complex step of the load model: the seed-000 quasi-steady model unless --loads "
                                   "or the flyer file names another), the eigenvalues of the averaged system, and "
                                   "compare with second-order averaging and Floquet analysis of the periodic orbit.")
    a.add_argument("flyer", nargs="?", default="hawkmoth", help="species name (see `flapdyn species`) or a .toml path "
                   "(default: hawkmoth)")
    add_flyer_arguments(a)
    a.add_argument("--third-order", action="store_true",
                   help="also find the equilibrium of third-order averaging (slower, about 50 ms more)")
    a.add_argument("--no-floquet", action="store_true",
                   help="skip higher-order averaging and Floquet analysis (trim, derivatives, direct averaging only)")
    a.add_argument("--aero", choices=("linearized", "full"), default="linearized",
                   help="loads of the time-periodic system for averaging and Floquet: the load model linearized at "
                        "the trim state (seed 001 eq. 8, default) or its full nonlinear loads")
    a.add_argument("--floquet-steps", type=int, default=200, metavar="N",
                   help="RK4 steps per period to start Floquet with (even, 20 to 3200; doubled until converged)")
    add_old_name(a, "--steps", "--floquet-steps")
    a.add_argument("--statespace", action="store_true", help="also print the python-control StateSpace")
    a.add_argument("--time-varying", action="store_true",
                   help="with --json: add G(t) and g0(t) on the cycle quadrature nodes (derivatives.time_varying)")
    a.add_argument("--json", action="store_true", help="print one JSON object instead of the report")
    a.add_argument("--html", metavar="FILE.html",
                   help="also write the report as one self-contained HTML file (figures embedded, no scripts, no "
                        "network access; readable on a phone and in print) with the command and version that made it")
    a.add_argument("--overwrite", action="store_true", help="replace an existing --html file")

    s = sub.add_parser("species", help="list the built-in flyer data, print one, or write a starter flyer file",
                       description="List the flyer files shipped with flapdyn (name, species, description), print "
                                   "one of them (--show NAME: a starting point for your own file, with every value's "
                                   "citation), or write a commented starter file with the required fields marked "
                                   "(--template FILE.toml). Any command takes a shipped name or the path of your "
                                   "file; docs/flyer-files.md describes every field.")
    s.add_argument("--show", metavar="NAME", help="print the flyer file of a shipped flyer")
    s.add_argument("--template", metavar="FILE.toml", help="write a commented starter flyer file")
    s.add_argument("--overwrite", action="store_true", help="replace an existing --template file")
    s.add_argument("--json", action="store_true", help="print one JSON list (name, species, description, path)")

    loads_command.add_parser(sub)
    simulate_command.add_parser(sub)

    kapitza_command.add_parser(sub)
    budget_command.add_parser(sub)
    sweep_command.add_parser(sub)
    study_command.add_parser(sub)
    static_command.add_parser(sub)
    surrogate_command.add_parser(sub)
    markers_command.add_parser(sub)
    rig_command.add_parser(sub)

    from flapdyn.interfaces.bench import CASES, NEEDS_EXTRA

    b = sub.add_parser("bench", help="time the named cases against the plain (scalar loop) way",
                       description="Time each case (median of --repeat runs, one CPU unless --all-cores) and the "
                                   "plain way of doing the same work (scalar loops, SciPy integrators; median of "
                                   "--baseline-repeat runs) in the same run, and print both with their ratio.",
                       epilog="cases:\n" + "\n".join(
                           f"  {name:<28} {what}" + (f" [needs the {NEEDS_EXTRA[name]} extra]" if name in NEEDS_EXTRA
                                                     else "") for name, what in CASES.items()),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    b.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    b.add_argument("--repeat", type=int, default=15, help="timed repeats of each fast case (median reported)")
    b.add_argument("--baseline-repeat", type=int, default=3, help="timed repeats of each plain baseline")
    b.add_argument("--cases", metavar="NAMES", help="comma-separated case names (default: all)")
    b.add_argument("--all-cores", action="store_true", help="do not pin the benchmark to one CPU")
    return p


def main(argv=None) -> int:
    from flapdyn.errors import InputError, NumericalFailure

    parser = build_parser()
    args = None
    try:
        args = parser.parse_args(argv)
        args.argv = list(sys.argv[1:] if argv is None else argv)    # the command line, for reports (--html)
        if args.command is None:
            parser.print_help()
            return 0
        from threadpoolctl import threadpool_limits

        from flapdyn.numerics.allocator import keep_freed_memory

        keep_freed_memory()          # NumPy's temporaries keep their pages between calls (numerics.allocator)

        # one BLAS thread: flapdyn's matrices are small (Newton solves of at most ~100 x 100), where
        # a second OpenBLAS thread never pays and stalls the solve when another process holds a core
        with threadpool_limits(limits=1, user_api="blas"), warnings.catch_warnings():
            # NumPy's floating-point warnings ("overflow encountered in matmul") come from runs
            # that are reported as results with their reason (diverged, no answer, overflow):
            # on the terminal they are noise before that line
            warnings.filterwarnings("ignore", message="(overflow|invalid value|divide by zero|underflow) encountered",
                                    category=RuntimeWarning)
            return COMMANDS[args.command](args)
    except UsageError as exc:
        print(f"flapdyn: error: {exc}{did_you_mean(str(exc), parser, sys.argv[1:] if argv is None else argv)}",
              file=sys.stderr)
        return 2
    except BrokenPipeError:          # output piped into `head` and the like: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except InputError as exc:
        print(f"flapdyn: error: {error_line(exc, getattr(args, 'command', None))}", file=sys.stderr)
        return 2
    except NumericalFailure as exc:      # inside the allowed ranges, but the numbers could not go on
        print(f"flapdyn: error: {exc}", file=sys.stderr)
        return 2


def did_you_mean(message: str, parser, argv) -> str:
    """"; did you mean --frequency?" for a mistyped option of the command (difflib), else ""."""
    import difflib

    import re

    choice = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)$", message)
    if choice:
        close = difflib.get_close_matches(choice.group(1), re.findall(r"'([^']*)'", choice.group(2)), n=1, cutoff=0.6)
        return f"; did you mean {close[0]}?" if close else ""
    if not message.startswith("unrecognized arguments: "):
        return ""
    sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
    command = next((t for t in argv if sub is not None and t in sub.choices), None)
    options = list((sub.choices[command] if command else parser)._option_string_actions)
    hints = []
    for token in message.split(": ", 1)[1].split():
        if token.startswith("--"):
            close = difflib.get_close_matches(token.split("=")[0], options, n=1, cutoff=0.75)
            hints += close
    return f"; did you mean {' and '.join(hints)}?" if hints else ""


def cmd_analyze(args) -> int:
    from flapdyn.studies.report import analyze

    if args.time_varying and not args.json:
        raise UsageError("--time-varying adds series to the JSON output: use it with --json")
    from flapdyn.interfaces.outputs import prepare_output
    from flapdyn.interfaces.html_report import HTML_SUFFIXES

    html = prepare_output(args.html, "--html", HTML_SUFFIXES, overwrite=args.overwrite)     # before the work
    flyer, method, solve, notes = prepare_flyer(args)
    an = analyze(flyer, trim=method, trim_for=solve or None, notes=notes, stability=not args.no_floquet,
                 third_order=args.third_order, floquet_steps=args.floquet_steps, aero=args.aero)
    if method != "none" and not an.trim.success:
        raise_trim_failure(an.trim)
    if html is not None:
        from flapdyn.interfaces.html_report import analysis_html, write_html

        html = write_html(html, analysis_html(an, argv=getattr(args, "argv", None)))
    if args.json:
        out = an.as_dict()
        if html is not None:
            out["html"] = str(html)
        if args.time_varying:
            out["derivatives"]["time_varying"] = time_varying_dict(an.derivatives)
        if args.statespace:
            out["statespace"] = _statespace_text(an)
        print(json.dumps(finite_or_null(out), indent=2, default=_json_default))
    else:
        from flapdyn.interfaces.text_report import render

        sys.stdout.write(render(an))
        if args.statespace:
            print("\npython-control StateSpace (inputs: force/moment disturbances per unit mass / inertia)")
            print(_statespace_text(an))
        if html is not None:
            print(f"HTML report: {html}")
    return 0


def time_varying_dict(d) -> dict:
    """G(t) entries and g0(t) = (X0/m, Z0/m, M0/I_y) at the quadrature nodes, one cycle."""
    from flapdyn.studies.derivatives import NAMES

    out = {"t_s": d.t.tolist(), "weights": d.weights.tolist()}
    out.update({name: d.time_series(name).tolist() for name in NAMES})
    out.update({"X0_over_m": d.g0[:, 0].tolist(), "Z0_over_m": d.g0[:, 1].tolist(), "M0_over_Iy": d.g0[:, 2].tolist()})
    return out


def _statespace_text(an) -> str:
    from flapdyn.analysis.modes import to_statespace

    return str(to_statespace(an.averaged.matrix, ("u", "w", "q", "theta"), name=f"averaged hover {an.flyer.name}"))


def _json_default(obj):
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, complex):
        return {"re": obj.real, "im": obj.imag}
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    raise TypeError(type(obj).__name__)


def cmd_species(args) -> int:
    from flapdyn.models.species import list_species

    if args.show is not None and args.template is not None:
        raise UsageError("--show prints a shipped flyer file, --template writes a starter file: give one of them")
    if args.show is not None:
        return _show_species(args.show)
    if args.template is not None:
        return _write_template(args.template, args.overwrite)
    rows = list_species()
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        print(f"{r['name']:<{width}}  {r['species']:<20}  {r['description']}")
    return 0


def _show_species(name: str) -> int:
    """Print a shipped flyer file as it is (comments and citations included)."""
    from flapdyn.errors import InputError
    from flapdyn.models.species import data_dir

    path = data_dir() / f"{name}.toml"
    if "/" in name or not path.is_file():
        known = ", ".join(sorted(p.stem for p in data_dir().glob("*.toml")))
        raise InputError("--show", name, f"not a shipped flyer; known: {known} (your own file: just open it)")
    sys.stdout.write(path.read_text(encoding="utf-8"))
    return 0


def _write_template(target: str, overwrite: bool) -> int:
    from flapdyn.interfaces.outputs import prepare_output, write_output
    from flapdyn.models.flyer_schema import starter_file_text

    path = prepare_output(target, "--template", (".toml",), overwrite=overwrite)
    text = starter_file_text()
    write_output(path, lambda tmp: tmp.write_text(text, encoding="utf-8"), "--template")
    print(f"wrote {path}: fill in the fields marked REQUIRED, then run e.g. `flapdyn analyze {path}`")
    return 0


def cmd_bench(args) -> int:
    from flapdyn.interfaces.bench import render_bench, run_bench

    if args.repeat < 1 or args.baseline_repeat < 1:
        raise UsageError(f"--repeat = {args.repeat}, --baseline-repeat = {args.baseline_repeat}: must be >= 1")
    only = [c.strip() for c in args.cases.split(",") if c.strip()] if args.cases else None
    result = run_bench(repeat=args.repeat, baseline_repeat=args.baseline_repeat, only=only,
                       one_core=not args.all_cores)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        sys.stdout.write(render_bench(result))
    return 0


COMMANDS = {"analyze": cmd_analyze, "species": cmd_species, "bench": cmd_bench, "simulate": simulate_command.run,
            "kapitza": kapitza_command.run, "budget": budget_command.run, "sweep": sweep_command.run,
            "study": study_command.run, "static": static_command.run, "loads": loads_command.run,
            "surrogate": surrogate_command.run, "markers": markers_command.run, "rig": rig_command.run}


if __name__ == "__main__":
    sys.exit(main())
