"""Command line: ``hybrid-uwx run | cases | info | validate``.

Bad input (unknown case or parameter, malformed file, unwritable folder, ...) gives one
line on stderr and exit code 2, never a traceback; so does a run that fails (NaN, ...).
SIGINT/SIGTERM during a run write a checkpoint, print one line and exit with 128 + signal.
Output into a closed pipe (``hybrid-uwx cases --describe NAME | head``) ends quietly.
"""
import argparse
import os
import sys
from pathlib import Path

from .io.case import DEFAULT_CASE


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"hybrid-uwx: error: {message} (see hybrid-uwx --help)\n")


def _default_out(case_name):
    base = Path("runs") / case_name.replace(".toml", "").replace("/", "_")
    out = base
    k = 2
    while out.exists() and any(out.iterdir()):
        out = Path(f"{base}-{k}")
        k += 1
    return out


def _cmd_run(args):
    # under an MPI launcher rank 0 runs the case, the other ranks serve its solver calls
    from .parallel import run_on_ranks
    _set_threads(args.threads)
    return run_on_ranks(_run_case, args)


def _run_case(args):
    # the driver (numba, h5py) is imported only once the input is known to be good, so
    # that bad input is answered quickly
    from .errors import UserError
    from .io.case import load_case
    if args.resume:
        if args.case or args.set or args.out:
            raise UserError("--resume takes the run folder only (no case, --set or --out); "
                            "the case comes from its case.toml")
        from . import driver
        driver.run(None, out=args.resume, resume=True, quiet=args.quiet)
        return 0
    case = load_case(args.case or DEFAULT_CASE, args.set)
    out = Path(args.out) if args.out else _default_out(Path(case.name).name)
    from . import driver
    driver.run(case, out=out, quiet=args.quiet)
    return 0


def _set_threads(threads):
    from .errors import UserError
    if threads is not None:
        import numba
        if not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
            raise UserError(f"--threads {threads} is not allowed: must be an integer from 1 "
                            f"to {numba.config.NUMBA_NUM_THREADS} (the threads available)")
        numba.set_num_threads(threads)


def _writable_file(path, option):
    from .errors import UserError
    folder = Path(path).resolve().parent
    if not folder.is_dir() or not os.access(folder, os.W_OK) or Path(path).is_dir():
        raise UserError(f"{option} {path}: cannot write a file there (folder missing, "
                        "read-only, or the path is a folder)")


def _cmd_validate(args):
    from .errors import UserError
    _set_threads(args.threads)
    if args.json:
        _writable_file(args.json, "--json")
    if args.plots and Path(args.plots).exists() and not Path(args.plots).is_dir():
        raise UserError(f"--plots {args.plots}: is a file, expected a folder")
    mode = "full" if args.full else "quick"
    out = Path(args.out) if args.out else Path("runs") / f"validate-{mode}"
    from . import validate
    log = (lambda *a: None) if args.quiet else (lambda text: print(text, flush=True))
    # each run shows its live status line (steps, simulated time, rate, time left) on a
    # terminal and writes it to its run.log
    report = validate.validate(mode, out=out, quiet=args.quiet, log=log)
    print(validate.format_table(report))
    if args.json:
        import json
        Path(args.json).write_text(json.dumps(validate.to_json(report), indent=2))
    if args.plots:
        for path in validate.write_plots(report, args.plots):
            print(f"plot: {path}")
    failed = [c["name"] for c in report["checks"] if not c["pass"]]
    if failed:
        print(f"hybrid-uwx validate: FAILED {len(failed)} of {len(report['checks'])} checks "
              "(accuracy and consistency): " + "; ".join(failed))
        return 1
    print(f"hybrid-uwx validate: all {len(report['checks'])} checks passed (accuracy and "
          "consistency)")
    return 0


def _cmd_cases(args):
    from .io.case import builtin_case_files, describe
    if args.describe:
        print(describe(args.describe))
        return 0
    cases = builtin_case_files()
    width = max(len(n) for n in cases)
    for name, table in cases.items():
        print(f"{name.ljust(width)}  {table['description']}")
    return 0


def _cmd_info(args):
    from .io.records import run_record
    from .parallel import library_summary, world
    if world() is not None and not world().is_root:
        return 0  # under mpiexec rank 0 speaks for all
    rec = run_record()
    print(f"hybrid-uwx {rec['version']} (git {rec['git_commit'] or 'n/a'})")
    for name, version in rec["dependencies"].items():
        print(f"  {name:12s} {version}")
    print(f"  threads      {rec['threads']}")
    print(f"  threading    {rec['threading_layer']}")
    print(f"  host         {rec['host']} ({rec['platform']})")
    mpi = library_summary()
    if mpi is None:
        print("  mpi          mpi4py not installed (pip install 'hybrid-uwx[mpi]')")
    else:
        print(f"  mpi4py       {mpi['mpi4py']}")
        print(f"  mpi          {mpi['library']}")
        print(f"  ranks        {mpi['ranks']}")
    return 0


def build_parser():
    parser = _Parser(prog="hybrid-uwx", description="Near-field underwater explosion "
                     "simulation: SPH, finite volumes and their coupling.")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    run = sub.add_parser("run", help="run a built-in case or a case file")
    run.add_argument("case", nargs="?", help=f"built-in case name or TOML file (default {DEFAULT_CASE})")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="override a parameter (repeatable)")
    run.add_argument("--out", help="output folder (default runs/<case>)")
    run.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its newest checkpoint")
    run.add_argument("--quiet", action="store_true", help="no progress output")
    run.add_argument("--threads", type=int, help="numba threads (default: all)")
    run.set_defaults(func=_cmd_run)
    cases = sub.add_parser("cases", help="list built-in cases")
    cases.add_argument("--describe", metavar="NAME", help="print the parameters of a case")
    cases.set_defaults(func=_cmd_cases)
    info = sub.add_parser("info", help="versions, threads and threading layer")
    info.set_defaults(func=_cmd_info)
    val = sub.add_parser("validate", help="the SPH shock runs against the 1D reference and "
                         "Zamyshlyaev (accuracy), against each other (consistency), and their "
                         "cost, in one table (exit 1 if a checked line fails)")
    speed = val.add_mutually_exclusive_group()
    speed.add_argument("--quick", action="store_true",
                       help="axisymmetric 1 mm, 3D and axisymmetric 4 mm (the default; about "
                       "10 min on two cores)")
    speed.add_argument("--full", action="store_true",
                       help="3D at 3 mm, held-out gauges at 5 and 12 r0, a finer 1D reference "
                       "(about 30 min on two cores; resumes from checkpoints)")
    val.add_argument("--json", metavar="FILE", help="write the numbers as JSON")
    val.add_argument("--plots", metavar="DIR", help="write pressure-history PNGs")
    val.add_argument("--out", help="folder of the runs (default runs/validate-<mode>)")
    val.add_argument("--quiet", action="store_true", help="no progress lines")
    val.add_argument("--threads", type=int, help="numba threads (default: all)")
    val.set_defaults(func=_cmd_validate)
    return parser


def _one_line(text):
    return " ".join(str(text).split())


def main(argv=None):
    from .errors import Interrupted, RunFailure, UserError
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        code = args.func(args)
        sys.stdout.flush()
        return code
    except (UserError, RunFailure) as err:
        print(f"hybrid-uwx: error: {_one_line(err)}", file=sys.stderr)
        return err.exit_code
    except Interrupted as err:
        print(f"hybrid-uwx: stopped: {_one_line(err)}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("hybrid-uwx: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader closed the pipe (| head): stop writing, without a traceback at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
