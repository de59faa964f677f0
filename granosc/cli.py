"""The ``granosc`` command: a thin shell over the Python API.

Bad input (an unknown law, an out-of-range value, a malformed model file, a
broken plugin in strict mode) prints one line ``granosc: error: ...`` and
exits with status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import math
import os
import re
import sys
from collections.abc import Sequence
from typing import NoReturn

# Only what parsing the command line needs is imported here: numpy, sympy,
# scipy and matplotlib load inside the commands that use them, so that
# `granosc --help` (and every sub-command's --help) imports none of them and
# a cached `granosc laws` imports no plugin.
from .errors import GranoscError, clip
from .interrupt import CTRL_C

__all__ = ["entry", "main"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, status 2, no usage dump
        self.exit(2, f"granosc: error: {message} (see '{self.prog} --help')\n")


def _warn(messages) -> None:
    for message in messages:
        print(f"granosc: warning: {message}", file=sys.stderr)


def _registry():
    from .plugin.registry import get_registry_and_warnings

    reg, messages = get_registry_and_warnings()
    _warn(messages)
    return reg


def _model_file(args):
    from .io.modelfile import load, load_scenario

    reg = _registry()
    if getattr(args, "model", None):
        if getattr(args, "scenario", None):
            raise GranoscError("give a model file or --scenario, not both")
        return load(args.model, registry=reg)
    return load_scenario(getattr(args, "scenario", None), registry=reg)


def _inputs(args) -> list[str]:
    """The files a command reads, which it never writes over."""
    return [args.model] if getattr(args, "model", None) else []


def _targets(args, **named) -> dict:
    """The output files given on the command line (``csv=args.csv, plot=...``),
    checked before any work: not an input, not a directory or device, a
    figure's extension a format, no two the same file (the second would
    replace the first).  Returns name -> Path (None where not given)."""
    from .output.files import check_target, same_file

    out: dict = {}
    for name, path in named.items():
        if path is None:
            out[name] = None
            continue
        target = check_target(path, _inputs(args), figure=name == "plot")
        for other, seen in out.items():
            if seen is not None and same_file(seen, target):
                raise GranoscError(f"--{name} {path}: the same file as --{other}; give each output its own name")
        out[name] = target
    return out


def _write_csv(result, path) -> str:
    """``result.write_csv`` into ``path`` under a temporary name, renamed when complete."""
    from .output.files import atomic_path

    with atomic_path(path) as tmp:
        result.write_csv(tmp)
    return str(path)


def _dump(data) -> None:
    print(json.dumps(data, indent=2, allow_nan=False))


def _analysis(mf):
    try:
        return mf.model.equilibria()
    except GranoscError as exc:
        raise GranoscError(f"{mf.source}: {exc}") from None


def _solve(mf, samples: int = 0, max_samples: int | None = None):
    """Integrate the model file's [initial] over its [solve]; needs both.
    ``[solve] max_steps`` and ``max_samples`` (``--max-samples``) raise the solver's limits."""
    from .analysis.oscillator import MAX_SAMPLES, MAX_STEPS, solve

    for table, value in (("initial", mf.initial), ("solve", mf.solve)):
        if value is None:
            raise GranoscError(f"{mf.source}: solving needs an [{table}] table")
    settings = mf.solve
    if settings.duration is None and settings.periods is None:
        raise GranoscError(f"{mf.source}: [solve] must give duration or periods")
    try:
        start, rate = mf.start()
        return solve(
            mf.model,
            nu=start,
            rate=rate,
            duration=settings.duration,
            periods=settings.periods,
            rtol=settings.rtol or 1e-10,
            atol=settings.atol,
            method=settings.method or "DOP853",
            max_step=settings.max_step or float("inf"),
            samples=samples,
            max_steps=settings.max_steps or MAX_STEPS,
            max_samples=max_samples or MAX_SAMPLES,
        )
    except GranoscError as exc:
        raise GranoscError(f"{mf.source}: {exc}") from None


def cmd_run(args, solve: bool = True) -> int:
    """``run``: the model and its equilibria; then, if the file says how, the
    orbit from [initial] over [solve], with its figure.  ``analyze``: the
    first part only."""
    from .output.report import analysis_text, model_text, trajectory_text

    mf = _model_file(args)
    analysis = _analysis(mf)
    tr = figure = failure = None
    if solve and mf.initial is not None and mf.solve is not None:
        from .output.plot import plot_trajectory

        try:
            tr = _solve(mf, samples=2000)
        except GranoscError as exc:  # report the analysis, then the failure
            failure = exc
        if tr is not None:
            from .output.files import OutputDir, slug

            out = OutputDir(args.out, force=args.force, inputs=_inputs(args))
            # the name comes from the file: a slug, so that it cannot choose where the figure goes
            figure = plot_trajectory(
                tr,
                out.file(f"{slug(mf.name or 'model')}.png"),
                title=f"{mf.name}: f = {tr.frequency_hz:.4g} Hz, amplitude {tr.amplitude:.3g}",
                model=mf.model,
            )
            out.finish()
    if args.json:
        if failure is not None:
            raise failure
        record = {**analysis.to_dict(), "source": mf.source}
        if tr is not None:
            record["trajectory"] = tr.to_dict()
            record["figure"] = str(figure)
        _dump(record)
        return 0
    print(model_text(mf.model, title=f"{mf.name or mf.source}  ({mf.source})", description=mf.description))
    print(analysis_text(analysis))
    if tr is not None:
        print(trajectory_text(tr))
        print(f"\nfigure: {figure}")
    if failure is not None:
        raise failure
    return 0


def cmd_analyze(args) -> int:
    """``analyze``: the model and its equilibria."""
    return cmd_run(args, solve=False)


def cmd_solve(args) -> int:
    """``solve``: integrate the oscillator and compare with the exact orbit."""
    from .output.report import trajectory_text

    mf = _model_file(args)
    target = _targets(args, csv=args.csv, plot=args.plot)
    tr = _solve(mf, samples=args.samples if (args.csv or args.plot) else 0, max_samples=args.max_samples)
    written = []
    if args.csv:
        written.append(_write_csv(tr, target["csv"]))
    if args.plot:
        from .output.plot import plot_trajectory

        written.append(
            str(
                plot_trajectory(
                    tr,
                    target["plot"],
                    title=f"{mf.name or mf.source}: f = {tr.frequency_hz:.4g} Hz, amplitude {tr.amplitude:.3g}",
                    model=mf.model,
                )
            )
        )
    if args.json:
        _dump({**tr.to_dict(), "source": mf.source, "files": written})
        return 0
    print(f"model: {mf.name or mf.source}  ({mf.source})")
    print(trajectory_text(tr))
    for path in written:
        print(f"wrote {path}")
    return 0


def cmd_reproduce(args) -> int:
    """``reproduce``: the paper's figures 4 and 6 and the checks of its claims."""
    from .dem.claims import SOURCE, ReferenceClaims
    from .output.reproduce import reproduce

    reg = _registry()
    # the paper's DEM claims, checked against the DEM reference data set (read and verified before any experiment)
    dem = ReferenceClaims(args.dem_reference, registry=reg)
    result = reproduce(args.out, args.scenario or None, registry=reg, force=args.force, revise_claims=dem)
    if args.json:
        _dump(result.to_dict())
        return 0
    verdict = {True: "PASS", False: "FAIL", None: "n/a "}
    for exp in result.experiments:
        print(f"{exp.figure}: {exp.title}")
        for c in exp.curves:
            if c.trajectory is None:
                print(f"  {c.label}: failed: {c.error}")
            else:
                tr = c.trajectory
                print(
                    f"  {c.label}: f = {tr.frequency_hz:.4g} Hz, amplitude {tr.amplitude:.3g}, "
                    f"nu {tr.nu_min:.4f} to {tr.nu_max:.4f}"
                )
        for cl in exp.claims:
            print(f"  [{verdict[cl.passed]}] {cl.statement}")
            if SOURCE in cl.source:  # the DEM claims: their numbers here, not only in summary.md
                print(f"         {cl.evidence}")
        print()
    print("wrote " + ", ".join(str(f) for f in result.files))
    return 0


def _varied(mf, name: str, text: str, log: bool, unit: str | None, max_points: int | None = None):
    """The resolved quantity name, its SI values, and its display unit and scale."""
    from .analysis.sweep import MAX_POINTS, parse_range

    q = mf.model.quantity(name, role="quantity to vary")
    name, si = q.name, q.unit
    values = parse_range(text, log, unit, si, mf.units, max_points=max_points or MAX_POINTS)
    shown, scale = si, 1.0
    if unit:
        from .units import parse_quantity

        shown, scale = unit, parse_quantity(f"1 {unit}", si, name=name, reduced=mf.units)
    return name, values, shown, scale


def cmd_bifurcation(args) -> int:
    """``bifurcation``: equilibria against one quantity, with the folds."""
    from .analysis.bifurcation import bifurcation

    mf = _model_file(args)
    name, values, unit, scale = _varied(mf, args.param, args.range, args.log, args.unit, args.max_points)
    target = _targets(args, plot=args.plot, csv=args.csv)
    try:
        result = bifurcation(mf.model, name, values)
    except GranoscError as exc:
        raise GranoscError(f"{mf.source}: {exc}") from None
    written = []
    if args.plot:
        from .output.plot import plot_bifurcation

        written.append(str(plot_bifurcation(result, target["plot"], unit=unit, scale=scale, log=args.log)))
    if args.csv:
        written.append(_write_csv(result, target["csv"]))
    if args.json:
        _dump({**result.to_dict(), "source": mf.source, "files": written})
        return 0
    counts = result.count()
    shown = "" if unit == "1" else f" {unit}"
    print(
        f"model: {mf.name or mf.source}; {name} from {values[0] / scale:.6g} to {values[-1] / scale:.6g}{shown} "
        f"({len(values)} values)"
    )
    print(f"equilibria per value: {counts.min()} to {counts.max()}")
    for f in result.folds:
        print(f"  {f.kind:<8} at {name} = {f.value / scale:.12g}{shown}, nu = {f.nu:.12f}")
    if not result.folds:
        print("  no fold in this range")
    for path in written:
        print(f"wrote {path}")
    return 0


#: The largest value ``--max-points`` and ``--max-samples`` take: a bound on
#: the bound, so that a typo of digits is not a job of terabytes.
LIMIT_CEILING = 10**9

#: The address schemes of a Dask scheduler (``distributed.comm``'s backends).
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "inproc", "ucx")
_SCHEDULER = re.compile(
    r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>[A-Za-z0-9._-]+|\[[0-9A-Fa-f:.]+\])"
    r"(?::(?P<port>\d{1,5}))?(?:/[A-Za-z0-9._/-]*)?$"
)  # inproc://host/pid/n has a path


def _check_scheduler(address: str) -> None:
    """``address`` has the form of a scheduler address (``tcp://host:8786``,
    ``host:8786``), with a known scheme; checked before dask is asked."""
    match = _SCHEDULER.match(address.strip())
    if match is None:
        raise GranoscError(
            f"--scheduler {clip(repr(address))}: expected a scheduler address such as tcp://host:8786 or host:8786"
        )
    scheme = match.group("scheme")
    if scheme is not None and scheme.lower() not in SCHEDULER_SCHEMES:
        raise GranoscError(
            f"--scheduler {clip(repr(address))}: unknown address scheme {clip(repr(scheme))}; "
            f"expected one of {', '.join(SCHEDULER_SCHEMES)}"
        )


@contextlib.contextmanager
def _sweep_executor(args):
    """``(executor, chunks)`` for ``sweep``: a Dask cluster's (``--scheduler``,
    two chunks per thread), a pool of ``--workers`` processes, or ``(None,
    None)`` for sweep's own pool; closed afterwards."""
    if args.scheduler is not None:
        if not args.scheduler.strip():  # an empty address would otherwise run locally, unasked
            raise GranoscError("--scheduler '': expected a scheduler address (tcp://host:port)")
        if args.scheduler.strip() == "local":
            with _local_cluster(args.workers) as client:
                yield client.get_executor(), 2 * (sum(client.nthreads().values()) or 1)
            return
        _check_scheduler(args.scheduler)
        try:
            from distributed import Client
        except ImportError:
            raise GranoscError("--scheduler needs dask.distributed: pip install 'granosc[dask]'") from None
        try:
            client = Client(args.scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as exc:  # ValueError: an address dask cannot parse
            raise GranoscError(f"--scheduler {clip(args.scheduler)}: cannot connect: {clip(exc, 200)}") from None
        try:
            yield client.get_executor(), 2 * (sum(client.nthreads().values()) or 1)
        finally:
            client.close()
    elif args.workers:
        from .analysis.pool import process_pool

        # on an interrupt the pool cancels what is pending and ends its workers at once
        with process_pool(args.workers) as executor:
            yield executor, None
    else:
        yield None, None


#: Where ``--scheduler local`` binds what it must listen on: 127.0.0.1, a free port.
LOOPBACK_ANY_PORT = "127.0.0.1:0"


@contextlib.contextmanager
def _local_cluster(workers: int | None):
    """``--scheduler local``: a Dask ``LocalCluster`` of ``workers`` processes (default one
    per core), one thread each, listening on 127.0.0.1 only, no dashboard; closed afterwards."""
    import logging

    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise GranoscError("--scheduler local needs dask.distributed: pip install 'granosc[dask]'") from None
    # no dashboard; the scheduler's HTTP server (health routes) on a free port of 127.0.0.1, not on 8787
    with (
        LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": LOOPBACK_ANY_PORT},
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def _sweep_to_store(args, mf, params) -> int:
    """``sweep --zarr PATH``: the grid chunk by chunk into a Zarr store, resumed where
    an earlier run of the same command stopped."""
    from .analysis.store import require_zarr, sweep_to_store
    from .analysis.sweep import terminal_progress

    for flag, given in (("--csv", args.csv), ("--plot", args.plot), ("--integrate", args.integrate)):
        if given:
            raise GranoscError(
                f"{flag} cannot go with --zarr (the store holds every column of the exact "
                "sweep; read it with granosc.analysis.store.open_store)"
            )
    require_zarr()  # before a cluster is started
    progress = terminal_progress if sys.stderr.isatty() and not args.json else None
    with _sweep_executor(args) as (executor, in_flight):
        try:
            start, rate = mf.start()
            result = sweep_to_store(
                mf.model,
                params,
                nu=start,
                rate=rate,
                path=args.zarr,
                executor=executor,
                progress=progress,
                in_flight=in_flight,
                **({"max_points": args.max_points} if args.max_points else {}),
            )
        except GranoscError as exc:
            raise GranoscError(f"{mf.source}: {exc}") from None
    if args.json:
        _dump({**result.to_dict(), "source": mf.source, "files": [result.path]})
        return 0
    print(
        f"model: {mf.name or mf.source}; {result.count} points ({result.method}), {result.computed} computed "
        "now; orbits: " + ", ".join(f"{k} {n}" for k, n in result.kinds.items())
    )
    low, high = result.frequency_range
    if math.isfinite(low):
        print(f"frequency {low:.6g} to {high:.6g} Hz")
    print(f"wrote {result.path}")
    return 0


def cmd_sweep(args) -> int:
    """``sweep``: frequency, amplitude and orbit type over a grid of values."""
    import numpy as np

    from .analysis.sweep import MAX_POINTS, MEMORY_POINTS, StreamedSweep, sweep, terminal_progress

    mf = _model_file(args)
    if len(args.param) != len(args.range):
        raise GranoscError(f"give one --range per --param ({len(args.param)} --param, {len(args.range)} --range)")
    units = args.unit or [None]
    if len(units) not in (1, len(args.param)):
        raise GranoscError(f"give --unit once, or once per --param ({len(args.param)} --param, {len(units)} --unit)")
    units = units * len(args.param) if len(units) == 1 else units
    params, display = {}, []
    for name, text, unit_ in zip(args.param, args.range, units, strict=True):
        given = name
        name, values, unit, scale = _varied(mf, name, text, args.log, unit_, args.max_points)
        if name in params:  # a dict would keep only the last range
            raise GranoscError(f"--param {given}: {name} is given more than once; give each quantity once")
        params[name] = values
        display.append((unit, scale))
    if mf.initial is None:
        raise GranoscError(f"{mf.source}: a sweep needs an [initial] table (where each orbit starts)")
    if args.zarr:
        return _sweep_to_store(args, mf, params)
    target = _targets(args, csv=args.csv, plot=args.plot)
    memory = args.memory_points or MEMORY_POINTS
    total = math.prod(len(v) for v in params.values())
    # past the work limit, sweep() refuses the grid whatever is given
    streamed = memory < total <= (args.max_points or MAX_POINTS)
    if streamed and not args.csv:
        raise GranoscError(
            f"a grid of {total} points is more than "
            f"--memory-points {memory} kept in memory; give --csv FILE to write its rows as they "
            "are computed, or raise --memory-points"
        )
    if streamed and args.plot:
        raise GranoscError(
            f"--plot: a grid of more than --memory-points {memory} points is streamed to --csv and "
            "not kept for a figure; plot from the CSV, or sweep fewer points"
        )
    progress = terminal_progress if sys.stderr.isatty() and not args.json else None
    with _sweep_executor(args) as (executor, chunks):
        try:
            start, rate = mf.start()
            result = sweep(
                mf.model,
                params,
                nu=start,
                rate=rate,
                method="integrate" if args.integrate else "exact",
                executor=executor,
                progress=progress,
                chunks=chunks,
                memory_points=memory,
                out=target["csv"] if streamed else None,
                **({"max_points": args.max_points} if args.max_points else {}),
            )
        except GranoscError as exc:
            raise GranoscError(f"{mf.source}: {exc}") from None
    if isinstance(result, StreamedSweep):
        if args.json:
            _dump({**result.to_dict(), "source": mf.source, "files": [result.path]})
            return 0
        print(
            f"model: {mf.name or mf.source}; {result.count} points ({result.method}), streamed; orbits: "
            + ", ".join(f"{k} {n}" for k, n in result.kinds.items())
        )
        low, high = result.frequency_range
        if math.isfinite(low):
            print(f"frequency {low:.6g} to {high:.6g} Hz")
        print(f"wrote {result.path}")
        return 0
    written = []
    if args.csv:
        written.append(_write_csv(result, target["csv"]))
    if args.plot:
        from .output.plot import plot_sweep

        unit, scale = display[0]
        second_unit, second_scale = display[1] if len(display) > 1 else ("1", 1.0)
        written.append(
            str(
                plot_sweep(
                    result,
                    target["plot"],
                    unit=unit,
                    scale=scale,
                    log=args.log,
                    second_unit=second_unit,
                    second_scale=second_scale,
                )
            )
        )
    if args.json:
        _dump({**result.to_dict(), "source": mf.source, "files": written})
        return 0
    freq = result.column("frequency_hz")
    kinds = {k: int(np.sum(result.column("kind") == k)) for k in sorted(set(result.column("kind")))}
    print(
        f"model: {mf.name or mf.source}; {len(result)} points ({result.method}); orbits: "
        + ", ".join(f"{k} {n}" for k, n in kinds.items())
    )
    unit, scale = display[0]
    head = f"  {result.names[0]} ({unit})" if unit != "1" else f"  {result.names[0]}"
    print(f"{head:<28} {'f (Hz)':>12} {'amplitude':>12} {'kind':>10}")
    step = max(1, len(result) // 12)
    for p in map(result.point, range(0, len(result), step)):  # a dozen rows: not every point as an object
        print(f"  {p.values[result.names[0]] / scale:<26.6g} {p.frequency_hz:>12.6g} {p.amplitude:>12.4g} {p.kind:>10}")
    finite = freq[np.isfinite(freq)]
    if len(finite):
        print(f"frequency {finite.min():.6g} to {finite.max():.6g} Hz")
    for path in written:
        print(f"wrote {path}")
    return 0


def cmd_booming(args) -> int:
    """``booming``: Hertz stiffness of bulk grains against the booming band."""
    from .analysis.booming import booming

    if not args.model and not args.scenario:
        # the plugin that ships the booming scenario marks it (Scenario.default_for), not the CLI
        args.scenario = _registry().default_scenario("booming").name
    mf = _model_file(args)
    try:
        b = booming(mf, registry=_registry())
    except GranoscError as exc:
        raise GranoscError(f"{mf.source}: {exc}") from None
    if args.json:
        _dump({**b.to_dict(), "source": mf.source})
        return 0
    s = mf.booming
    lo, hi = b.band_hz
    print(f"model: {mf.name or mf.source}  ({mf.source})")
    print(
        f"grains: G = {s.G:.4g} Pa, psi = {s.psi:g}, {s.contacts:g} contacts per particle, "
        f"d = {float(mf.model.constant('d')):g} m, rho_s = {float(mf.model.constant('rho_s')):g} kg/m^3"
    )
    print(f"steady pressure p0 = {b.p0:.4g} Pa")
    print(f"Hertz contact stiffness K = {b.hertz_stiffness:.4g} N/m = {b.hertz_stiffness_mg_d:.4g} mg/d")
    print(f"chain-regime frequency (contact-branch centre): {b.chain_frequency_hz:.4g} Hz")
    if b.orbit_frequency_hz is not None:
        print(f"frequency of the [initial] orbit at that stiffness: {b.orbit_frequency_hz:.4g} Hz")
    verdict = "inside" if b.in_band else ("above" if b.chain_frequency_hz > hi else "below")
    print(f"booming band: {lo:g} to {hi:g} Hz: the Hertz stiffness gives a frequency {verdict} it")
    print(
        f"stiffness for the band: {b.needed_stiffness_mg_d[0]:.4g} to {b.needed_stiffness_mg_d[1]:.4g} mg/d "
        f"({b.needed_stiffness[0]:.4g} to {b.needed_stiffness[1]:.4g} N/m), "
        f"{b.hertz_stiffness_mg_d / b.needed_stiffness_mg_d[1]:.3g} to "
        f"{b.hertz_stiffness_mg_d / b.needed_stiffness_mg_d[0]:.3g} times softer than bulk Hertz contact"
    )
    print(
        f"fed back: K = {b.target_stiffness_mg_d:.4g} mg/d gives {b.target_check_hz:.4g} Hz "
        f"(aimed at {b.target_hz:.4g} Hz)"
    )
    return 0


def cmd_laws(args) -> int:
    """``laws``: every registered law, relation and scenario with its plugin;
    from the listing cache when no plugin changed (:mod:`granosc.plugin.listing`)."""
    from .plugin.listing import laws_listing

    listing = laws_listing(records=args.json)
    _warn(listing.warnings)
    if args.json:
        _dump({f"{kind}s": [item.record for item in listing.items[kind]] for kind in ("law", "relation", "scenario")})
        return 0
    for title, kind in (("laws", "law"), ("relations", "relation"), ("scenarios", "scenario")):
        print(f"{title}:")
        for item in listing.items[kind]:
            extra = ""
            if kind == "law":
                extra = " (" + ", ".join(item.parameters) + ")"
                if len(item.constructions) > 1:
                    extra += f" [constructions: {', '.join(item.constructions)}]"
            elif kind == "scenario" and item.default:
                extra = " [default]"
            print(f"  {item.name}{extra}: {item.summary}")
            print(f"      from plugin {item.plugin} ({item.distribution} {item.version})")
        print()
    return 0


def cmd_show(args) -> int:
    from .errors import unknown_name
    from .output.report import law_text, relation_text

    reg = _registry()
    name = args.name
    for kind in ("law", "relation", "scenario"):
        if name in reg.names(kind):
            info = reg.origin(kind, name)
            where = f"plugin {info.name} ({info.distribution} {info.version})"
            if kind == "law":
                spec = reg.law_spec(name)
                if args.json:
                    _dump({**spec.to_dict(), "plugin": info.name, "distribution": info.distribution})
                else:
                    print(law_text(spec, where))
            elif kind == "relation":
                rel = reg.relation(name)
                if args.json:
                    _dump({**rel.to_dict(), "plugin": info.name, "distribution": info.distribution})
                else:
                    print(relation_text(rel, where))
            else:
                sc = reg.scenario(name)
                if args.json:
                    _dump({**sc.to_dict(), "text": sc.text, "plugin": info.name})
                else:
                    print(f"scenario {sc.name}: {sc.summary}\n  provided by {where}\n")
                    print(sc.text)
            return 0
    known = reg.names("law") + reg.names("relation") + reg.names("scenario")
    raise unknown_name("law, relation or scenario", name, known)


def cmd_plugins(args) -> int:
    reg = _registry()
    plugins = reg.plugins()
    if args.json:
        _dump([p.to_dict() for p in plugins])
        return 0
    for p in plugins:
        provided = "; ".join(f"{k}s: {', '.join(v)}" for k, v in p.provides.items() if v) or "nothing"
        status = "" if p.status == "loaded" else f" [{p.status}{': ' + p.error if p.error else ''}]"
        took = "" if p.status == "disabled" else f", {p.load_seconds * 1e3:.0f} ms to load"
        print(f"{p.name}  ({p.distribution} {p.version}, {p.module}){status}{took}")
        print(f"    {provided}")
    return 0


def cmd_new_plugin(args) -> int:
    """``new-plugin``: write a plugin distribution (granosc.scaffold) and say what next."""
    from .scaffold import new_plugin

    out = new_plugin(args.name, args.dir, registry=_registry())
    print(f"wrote {out.directory}: distribution {out.distribution}, package {out.package}, law {out.law}")
    for f in out.files:
        print(f"  {f}")
    print(f'next: cd {out.directory} && pip install -e ".[test]" && python -m pytest')
    return 0


#: ``dem deck`` options that become :class:`granosc.dem.deck.ChuteSettings` fields when given.
_DECK_OPTIONS = {
    "angle": "angle",
    "prep_angle": "prep_angle",
    "prep_time": "prep_time",
    "duration": "run_time",
    "length": "length",
    "width": "width",
    "seed": "seed",
}


def cmd_dem_deck(args) -> int:
    """``dem deck``: a LAMMPS input for the model's chute flow (granosc.dem.deck)."""
    from .dem.deck import ChuteSettings, chute_setup, write_deck

    if not args.model and not args.scenario:
        raise GranoscError("dem deck needs a MODEL.toml (or --scenario NAME)")
    mf = _model_file(args)
    settings = ChuteSettings(
        **{field: getattr(args, option) for option, field in _DECK_OPTIONS.items() if getattr(args, option) is not None}
    )
    setup = chute_setup(mf, settings, stiffness=args.stiffness, restitution=args.restitution)
    deck = write_deck(setup, args.out, force=args.force, inputs=_inputs(args))
    if args.json:
        _dump(deck.to_dict())
        return 0
    c, s, u = setup.contact, setup.settings, setup.units
    print(f"model: {mf.name or mf.source}  ({mf.source})")
    print(
        f"chute: {setup.angle:g} deg after {s.prep_time:g} sqrt(d/g) at {s.prep_angle:g} deg, then "
        f"{s.run_time:g} sqrt(d/g); depth {setup.depth:g} d, nu0 {setup.nu0:g}, cross-section "
        f"{s.length:g} d x {s.width:g} d"
    )
    print(
        f"grains: {deck.flow_grains} flowing, {deck.base_grains} frozen in the base (seed {s.seed}); "
        f"d = {u.d:g} m, sqrt(d/g) = {u.time:.4g} s"
    )
    print(
        f"contacts: kn = {c.kn:.6g} m g/d (the model's K = {setup.K / u.stiffness:.6g} m g/d, halved), "
        f"kt = {c.kt:.6g} m g/d, gamma_n = {c.gamma_n:.6g} sqrt(g/d) for e = {c.restitution:g} "
        f"({c.base_restitution:.3g} on the base), gamma_t = {c.gamma_t:.6g} sqrt(g/d), mu = {c.friction:g}"
    )
    print(
        f"timestep {c.timestep:.6g} sqrt(d/g) (t_c/50); {deck.total_steps} steps (preparation to step "
        f"{deck.prep_steps}), a sample every {deck.sample_every}, a restart file every {deck.restart_every}"
    )
    for path in deck.files:
        print(f"wrote {path}")
    print(f"run: granosc dem run {deck.directory}   (or by hand: cd {deck.directory} && lmp -in in.chute)")
    return 0


def cmd_dem_run(args) -> int:
    """``dem run``: run (or resume) a deck in LAMMPS, with progress (granosc.dem.run)."""
    from .dem.run import RunStatus, run_deck

    summary = run_deck(args.directory, args.np)
    if args.json:
        _dump(summary.to_dict())
        return 0
    s = summary
    if s.status == RunStatus.ALREADY_FINISHED:
        print(
            f"{s.directory}: the run is finished (step {s.steps_done} of {s.total_steps}, t = "
            f"{s.simulated_time:.6g} sqrt(d/g)); nothing to run"
        )
        return 0
    rate = f", {s.steps_per_second:.0f} steps/s" if s.steps_per_second else ""
    begun = f"from step {s.resumed_from}" if s.resumed_from else "from the start"
    print(
        f"{s.directory}: finished: step {s.total_steps}, t = {s.simulated_time:.6g} sqrt(d/g); this run "
        f"{begun}, {s.steps_run} steps in {s.wall_seconds:.1f} s{rate} (LAMMPS {s.lammps.get('version')}, "
        f"{s.np} process{'es' if s.np > 1 else ''})"
    )
    print("samples: " + ", ".join(f"{name} {count}" for name, count in s.samples.items()))
    return 0


def cmd_spectrum(args) -> int:
    """``spectrum``: the settling transient and the dominant line of each signal of a CSV series
    (granosc.analysis.spectrum)."""
    from .analysis.spectrum import read_series_csv, spectrum
    from .output.files import check_target

    plot = check_target(args.plot, [args.file], figure=True) if args.plot else None
    series = read_series_csv(args.file, time=args.time, columns=args.column)
    results = spectrum(series, false_alarm=args.false_alarm)
    if plot is not None:
        from .output.plot import plot_signals

        plot_signals(series.time, results, series.signals, plot)
    if args.json:
        _dump(
            {
                "source": series.source,
                "time": series.time_name,
                "samples": int(series.time.size),
                "step": results[0].step,
                "signals": [r.to_dict() for r in results],
            }
        )
        return 0
    step = results[0].step
    print(
        f"{series.source}: {series.time.size} samples of {len(results)} signal(s), {series.time_name} = "
        f"{series.time[0]:.6g} to {series.time[-1]:.6g} (step {step:.6g}); frequencies in 1/(unit of "
        f"{series.time_name})"
    )
    for r in results:
        print(r.summary())
    if plot is not None:
        print(f"wrote {plot}")
    return 0


def _band(text: str) -> tuple[float, float]:
    """``--band LO:HI`` (d)."""
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise GranoscError(f"--band {clip(repr(text))}: expected LOW:HIGH in d, such as 33:35") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise GranoscError(f"--band {clip(repr(text))}: expected finite LOW < HIGH in d, such as 33:35")
    return lo, hi


def cmd_dem_analyse(args) -> int:
    """``dem analyse``: a LAMMPS run's series and slabs: line, amplitude, flow state (granosc.dem.analyse)."""
    from .dem.analyse import analyse_run, plot_run

    result = analyse_run(args.directory, false_alarm=args.false_alarm, band=_band(args.band))
    paths = plot_run(result, args.plot, force=args.force) if args.plot else []
    if args.json:
        _dump({**result.to_dict(), "figures": [str(p) for p in paths]})
        return 0
    for line in result.report():
        print(line)
    for path in paths:
        print(f"wrote {path}")
    return 0


def cmd_dem_reference(args) -> int:
    """``dem reference``: a finished run thinned into a DEM reference data set (granosc.dem.reference)."""
    import shlex

    from .dem.reference import DEFAULT_SLAB_HEIGHTS, write_reference

    heights: tuple[float, ...] = DEFAULT_SLAB_HEIGHTS
    if args.slabs is not None:
        try:
            heights = tuple(float(x) for x in args.slabs.replace(",", " ").split())
        except ValueError:
            raise GranoscError(
                f"--slabs {clip(repr(args.slabs))}: expected heights in d, such as '5 10 20 30'"
            ) from None
    command = ["granosc", "dem", "reference", args.directory, "--out", args.out]
    for option, value in (("--name", args.name), ("--slabs", args.slabs), ("--run-command", args.run_command)):
        if value is not None:
            command += [option, value]
    run = write_reference(
        args.directory,
        args.out,
        name=args.name,
        slab_heights=heights,
        run_command=args.run_command,
        command=shlex.join(command + (["--force"] if args.force else [])),
        force=args.force,
    )
    if args.json:
        _dump(run.to_dict())
        return 0
    meta = run.meta
    band = meta["check"]["nu_band"]["thinned"]
    print(
        f"{run.path}: {run.label}, seed {run.seed}, LAMMPS {run.lammps.get('banner', '?')} (package "
        f"{run.lammps.get('package', '?')}); {meta['source']['samples']} samples, {len(meta['thinning']['slabs'])} "
        f"of {meta['source']['slabs']} slabs, {sum(f['bytes'] for f in meta['files'].values())} bytes"
    )
    line = (
        f"line at {band['frequency']:.4g} +- {band['uncertainty']:.2g} sqrt(g/d), amplitude {band['amplitude']:.3g}"
        if band["significant"]
        else "no significant line"
    )
    print(f"check: nu({meta['thinning']['band'][0]:g}-{meta['thinning']['band'][1]:g} d) {line}, as the full run's")
    return 0


def _compare_models(args, many: bool):
    """The models of ``dem compare`` / ``fit``: --model FILE, or --scenario NAME (repeatable for compare);
    None when neither is given (compare: every fig. 6 reading; fit: the default scenario)."""
    from .io.modelfile import load, load_scenario

    scenarios = (args.scenario or []) if many else ([args.scenario] if args.scenario else [])
    if args.model and scenarios:
        raise GranoscError("give --model or --scenario, not both")
    reg = _registry()
    if args.model:
        return [load(args.model, registry=reg)]
    if scenarios:
        return [load_scenario(name, registry=reg) for name in scenarios]
    return None if many else [load_scenario(None, registry=reg)]


def cmd_dem_compare(args) -> int:
    """``dem compare``: a DEM run's line beside each reading's predictions (granosc.dem.compare)."""
    from .dem.compare import compare_run

    result = compare_run(
        args.directory, _compare_models(args, many=True), registry=_registry(), false_alarm=args.false_alarm
    )
    if args.json:
        _dump(result.to_dict())
    else:
        for line in result.report():
            print(line)
    if not result.line.significant:
        raise GranoscError(
            f"{args.directory}: the DEM run has no significant line in nu({result.line.band[0]:g}-"
            f"{result.line.band[1]:g} d): the model's side is above, there is nothing to compare "
            "it with (let the run go on)"
        )
    return 0


def cmd_fit(args) -> int:
    """``fit``: the model's free quantities fitted to DEM runs by least squares (granosc.dem.fit)."""
    from .dem.fit import fit_runs

    mf = _compare_models(args, many=False)[0]
    result = fit_runs(
        args.directories,
        mf,
        args.free,
        amplitudes=not args.frequencies_only,
        match=args.match,
        max_evaluations=args.max_evaluations,
        false_alarm=args.false_alarm,
    )
    if not result.converged:
        values = ", ".join(f"{p.name} = {p.value:.6g}" for p in result.parameters)
        raise GranoscError(
            f"fit did not converge after {result.evaluations} evaluations ({result.message}); last "
            f"values {values}, chi^2 = {result.chi_squared:.4g}"
        )
    if args.json:
        _dump(result.to_dict())
        return 0
    for line in result.report():
        print(line)
    return 0


def _model_source(p, metavar: str = "MODEL.toml", help_: str = "model file") -> None:
    p.add_argument("model", metavar=metavar, nargs="?", help=help_)
    p.add_argument("--scenario", metavar="NAME", help="a registered scenario instead of a file")


def _grid_args(p, many: bool) -> None:
    more = dict(action="append") if many else {}
    p.add_argument(
        "--param",
        required=True,
        metavar="NAME",
        **more,
        help="quantity to vary: nu0, phi, K or <law>.<parameter>" + (" (repeatable)" if many else ""),
    )
    p.add_argument(
        "--range",
        required=True,
        metavar="START:STOP:N",
        **more,
        help="its values; START and STOP may carry a unit ('1e4 mg/d:1e7 mg/d:200')",
    )
    p.add_argument("--log", action="store_true", help="geometric spacing, log axis")
    p.add_argument(
        "--max-points", metavar="N", type=int, help="allow more than 1000000 points (about 1 kB of memory each)"
    )
    if many:
        p.add_argument(
            "--unit",
            metavar="UNIT",
            action="append",
            help="unit of bare numbers in --range and of the plot axis: once for all, or once per --param",
        )
    else:
        p.add_argument("--unit", metavar="UNIT", help="unit of bare numbers in --range, and of the plot axis")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="granosc",
        description="Equation-of-state models of dense granular flows: laws, equilibria, stability and oscillations.",
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"granosc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser(
        "run",
        help="analyse the default model (or MODEL.toml / a scenario)",
        description="Load a model (the default scenario without arguments) and print its laws, "
        "parameters, equilibria and their stability.",
    )
    p.add_argument("model", nargs="?", metavar="MODEL.toml", help="model file (default: the default scenario)")
    p.add_argument("--scenario", metavar="NAME", help="a registered scenario instead of a file")
    p.add_argument(
        "--out", metavar="DIR", default="granosc-output", help="where to write the figure (default: granosc-output)"
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="write into DIR even if it holds files granosc did not write there (a file of the same name is replaced)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser(
        "analyze",
        help="equilibria and linear stability of a model file",
        description="Every equilibrium in the physical range with its branch, classification, "
        "Jacobian eigenvalues and, for centres, the linear frequency.",
    )
    _model_source(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser(
        "solve",
        help="integrate the oscillator from [initial] over [solve]",
        description="Integrate the homogeneous oscillator of a model from its [initial] state over "
        "its [solve] settings; report period, frequency, amplitude, range, law-edge "
        "crossings and energy drift, beside the exact orbit by quadrature.",
    )
    _model_source(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--csv", metavar="FILE", help="write t, nu, nu1, rate as CSV")
    p.add_argument("--plot", metavar="FILE", help="write a figure (PNG, PDF, SVG by extension)")
    p.add_argument("--samples", metavar="N", type=int, default=2000, help="samples for --csv/--plot (default 2000)")
    p.add_argument("--max-samples", metavar="N", type=int, help="allow more than 1000000 samples (32 bytes each)")
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser(
        "reproduce",
        help="regenerate the paper's figures 4 and 6 and check its claims",
        description="Run every shipped scenario with an [experiment] (paper figs. 4 and 6, and the "
        "literal readings of fig. 6); write <figure>.png, eos_<figure>.png, "
        "summary.json and summary.md.",
    )
    p.add_argument(
        "--out", metavar="DIR", default="granosc-reproduce", help="output directory (default: granosc-reproduce)"
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="write into DIR even if it holds files granosc did not write there (files of the same names are replaced)",
    )
    p.add_argument("--scenario", metavar="NAME", action="append", help="only this scenario (repeatable)")
    p.add_argument(
        "--dem-reference",
        metavar="DIR",
        help="the DEM reference data set the paper's DEM claims are "
        "checked against (default: the one granosc ships; granosc dem reference writes one)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser(
        "bifurcation",
        help="equilibria against one quantity, with the folds located exactly",
        description="The equilibria of a model as one quantity varies (a layer quantity such as nu0 "
        "or phi, or a law parameter such as K or linear_contact.K), coloured by "
        "stability; folds (spinodals) are located exactly.",
    )
    _model_source(p)
    _grid_args(p, many=False)
    p.add_argument("--plot", metavar="FILE", help="write the diagram")
    p.add_argument("--csv", metavar="FILE", help="write value, nu, kind, slope rows")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_bifurcation)

    p = sub.add_parser(
        "sweep",
        help="frequency, amplitude and orbit type over a parameter grid",
        description="Frequency (Hz), amplitude and orbit type of the orbit from [initial] as "
        "quantities vary; exact quadrature by default, integration with --integrate. "
        "Several --param/--range pairs make a grid.",
    )
    _model_source(p)
    _grid_args(p, many=True)
    p.add_argument("--integrate", action="store_true", help="integrate each orbit instead of quadrature (slower)")
    p.add_argument("--workers", type=int, metavar="N", help="processes (default: one per core; at most 4 per core)")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster (needs granosc[dask]); 'local' starts one here (--workers processes, on 127.0.0.1)",
    )
    p.add_argument(
        "--zarr",
        metavar="PATH",
        help="write every column into a chunked Zarr store as it is computed "
        "(needs granosc[dask]); re-run the same command to finish an interrupted one",
    )
    p.add_argument("--plot", metavar="FILE", help="write frequency and amplitude against the first quantity")
    p.add_argument(
        "--csv",
        metavar="FILE",
        help="write one row per point (a grid of more than --memory-points points is written as it is computed)",
    )
    p.add_argument(
        "--memory-points",
        metavar="N",
        type=int,
        help="points kept in memory at most (default "
        "1000000); a larger grid needs --csv, and is streamed to it in constant memory",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser(
        "booming",
        help="can bulk grain stiffness boom? Hertz stiffness against the booming band",
        description="From the grains' material ([booming] G, psi, contacts) the Hertz contact "
        "stiffness in mg/d, the chain-regime frequency it gives, the booming band, and "
        "the stiffness that would land in it (default: the scenario a plugin marks as "
        "the booming default).",
    )
    _model_source(p, "GRAINS.toml", "model file with a [booming] table")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_booming)

    p = sub.add_parser(
        "spectrum",
        help="settling transient, dominant frequency and its significance of measured series (CSV)",
        description="For each signal of a CSV file (a header row, a time column, evenly sampled): "
        "the settling transient (MSER-5) detected and removed, the Welch spectrum, the "
        "dominant line's frequency with its uncertainty, width, ratio to a running-median "
        "background against a stated false-alarm level, its amplitude, and a verdict "
        "(granosc.analysis.spectrum).",
    )
    p.add_argument("file", metavar="FILE.csv", help="the series: a header row naming the columns, one row per sample")
    p.add_argument("--time", metavar="NAME", help="the time column (default: the first column)")
    p.add_argument(
        "--column",
        metavar="NAME",
        action="append",
        help="a signal to analyse (repeatable; default: every column but the time)",
    )
    p.add_argument(
        "--false-alarm",
        metavar="P",
        type=float,
        default=0.01,
        help="probability that pure noise is declared a line (default 0.01)",
    )
    p.add_argument("--plot", metavar="FILE", help="write each signal and its spectrum (PNG, PDF, SVG by extension)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_spectrum)

    p = sub.add_parser(
        "laws",
        help="list registered laws, relations and scenarios",
        description="Every registered law, relation and scenario with the plugin and distribution that provided it.",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_laws)

    p = sub.add_parser(
        "show",
        help="formula, parameters and domain of a law (or relation, scenario)",
        description="Print the formula (pretty and LaTeX), parameters with units and valid "
        "ranges, and the domain where the law is active.",
    )
    p.add_argument("name", metavar="LAW", help="registered name")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_show)

    p = sub.add_parser(
        "plugins",
        help="list plugins with distribution and version",
        description="Every plugin seen (built-in and from entry points), its distribution, "
        "version, status and what it registered.",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_plugins)

    p = sub.add_parser(
        "new-plugin",
        help="write a new plugin distribution: one law, its tests, a README",
        description="Write an installable plugin distribution NAME (pyproject with the entry "
        "point, one contact law with a domain, tests with granosc.testing, a README) "
        "that passes its own tests; never overwrites a file.",
    )
    p.add_argument("name", metavar="NAME", help="distribution name (granosc-wall); package and law follow from it")
    p.add_argument("--dir", metavar="DIR", help="folder to write, new or empty (default: ./NAME)")
    p.set_defaults(func=cmd_new_plugin)

    p = sub.add_parser(
        "dem",
        help="discrete-element runs of a model's chute flow in LAMMPS",
        description="Discrete-element (DEM) chute flows of a model's grains in LAMMPS.",
    )
    dem = p.add_subparsers(dest="dem_action", metavar="ACTION", parser_class=_Parser)
    dem.required = True
    p = dem.add_parser(
        "deck",
        help="write a LAMMPS input for the model's chute flow",
        description="Write a LAMMPS input (in.chute, grains.data, deck.json) for the chute flow a "
        "model describes: its grains, depth H0 and inclination, Hookean contacts from "
        "its K (kn = K/2) and restitution e, a bumpy base of frozen grains, a "
        "preparation at a steeper angle, then the target angle (granosc.dem.deck).",
    )
    _model_source(p)
    p.add_argument("--out", metavar="DIR", required=True, help="directory to write the deck into")
    p.add_argument("--angle", metavar="DEG", type=float, help="target inclination, deg (default: the model's phi)")
    p.add_argument(
        "--stiffness",
        metavar="K",
        help="contact stiffness K instead of the model's, with a unit ('2e4 mg/d') or in N/m",
    )
    p.add_argument("--restitution", metavar="E", type=float, help="restitution e instead of the model's")
    p.add_argument("--prep-angle", metavar="DEG", type=float, help="inclination of the preparation, deg (default 24)")
    p.add_argument("--prep-time", metavar="T", type=float, help="length of the preparation, sqrt(d/g) (default 100)")
    p.add_argument(
        "--duration", metavar="T", type=float, help="length of the run at the target angle, sqrt(d/g) (default 1000)"
    )
    p.add_argument("--length", metavar="L", type=float, help="periodic length along the flow, d (default 10)")
    p.add_argument("--width", metavar="W", type=float, help="periodic width across the flow, d (default 10)")
    p.add_argument("--seed", metavar="N", type=int, help="seed of the base and the initial packing (default 11)")
    p.add_argument(
        "--force",
        action="store_true",
        help="write into DIR even if it holds files granosc did not write there (a LAMMPS run's outputs)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_dem_deck)
    p = dem.add_parser(
        "run",
        help="run a deck in LAMMPS, with progress; an interrupted run resumes",
        description="Run the deck in DIR with LAMMPS ('lmp' on PATH, or the executable "
        "GRANOSC_LMP names), with progress on stderr (simulated time, steps/s, time "
        "left). Run it again after an interruption (Ctrl-C, a kill, a machine stop): it "
        "goes on from the last restart file, and series.dat and slabs.dat come out as "
        "an uninterrupted run's (granosc.dem.run). The state is kept in DIR/run.json.",
    )
    p.add_argument("directory", metavar="DIR", help="a deck directory (granosc dem deck --out DIR)")
    p.add_argument(
        "--np", metavar="N", type=int, help="MPI processes (mpirun -np N; default 1, or the run's own when it resumes)"
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary at the end")
    p.set_defaults(func=cmd_dem_run)
    p = dem.add_parser(
        "analyse",
        help="analyse a LAMMPS run's outputs: oscillation line, amplitudes, flow state",
        description="Read a deck directory's series.dat and slabs.dat (LAMMPS fix ave/time and "
        "ave/chunk; a run still going is read up to its last whole sample), in reduced "
        "and SI units: the volume fraction in each slab and its oscillation amplitude, "
        "the dominant frequency of the band's volume fraction and of the centre-of-mass "
        "height with uncertainties, and whether the flow is steady, stopping or "
        "accelerating (granosc.dem.analyse).",
    )
    p.add_argument("directory", metavar="DIR", help="the deck's directory (only read)")
    p.add_argument(
        "--band",
        metavar="LO:HI",
        default="33:35",
        help="the slabs whose volume fraction is analysed, d (default 33:35, the paper's)",
    )
    p.add_argument(
        "--false-alarm",
        metavar="P",
        type=float,
        default=0.01,
        help="probability that pure noise is declared a line (default 0.01)",
    )
    p.add_argument("--plot", metavar="DIR", help="write series.png, spectra.png and slabs.png into DIR")
    p.add_argument(
        "--force", action="store_true", help="write the figures into a DIR holding files granosc did not write there"
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_dem_analyse)
    p = dem.add_parser(
        "reference",
        help="thin a finished run into a DEM reference data set",
        description="Thin the finished LAMMPS run in DIR into the DEM reference data set OUT (made "
        "if missing): its deck, every sample of its series (time, z_com, vx, ke, "
        "coordination) and of the volume fraction of the 33-35 d band and a few other "
        "slabs, gzipped, with the LAMMPS version, the seed and the commands; checked to "
        "give the full run's analysis (granosc.dem.reference). granosc reproduce checks "
        "the paper's DEM claims against such a data set.",
    )
    p.add_argument("directory", metavar="DIR", help="the deck's directory with its finished run (only read)")
    p.add_argument("--out", metavar="OUT", required=True, help="the data set's directory")
    p.add_argument("--name", metavar="NAME", help="the run's name in it (default MODEL_knKN_aANGLE)")
    p.add_argument(
        "--slabs",
        metavar="HEIGHTS",
        help="heights (d) whose slabs are kept besides the band's (default '5 10 15 20 25 30 38')",
    )
    p.add_argument("--run-command", metavar="TEXT", help="how LAMMPS was run, recorded (default deck.json's)")
    p.add_argument("--force", action="store_true", help="replace a run of that name in the data set")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_dem_reference)
    p = dem.add_parser(
        "compare",
        help="a DEM run's frequency and amplitude beside the model's, per reading of the paper",
        description="The dominant line of a run's volume fraction in 33-35 d (frequency, "
        "uncertainty, amplitude) beside each model's predictions at the deck's grains, depth, angle, "
        "restitution and K: (a) the orbit from the model's start, (b) the orbit of the DEM's "
        "amplitude about the same centre, (c) the linear frequency there; and whether each agrees "
        "(|f_model - f_DEM| <= 2.8 sigma_DEM + 0.2 f_model). Default: every fig. 6 reading shipped "
        "(granosc.dem.compare).",
    )
    p.add_argument("directory", metavar="DIR", help="the deck's directory with its run's outputs (only read)")
    p.add_argument("--model", metavar="MODEL.toml", help="compare this model file only")
    p.add_argument("--scenario", metavar="NAME", action="append", help="compare this scenario only (repeatable)")
    p.add_argument(
        "--false-alarm",
        metavar="P",
        type=float,
        default=0.01,
        help="probability that pure noise is declared a line (default 0.01)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_dem_compare)

    p = sub.add_parser(
        "fit",
        help="calibrate a model's free quantities to DEM runs by least squares",
        description="Fit the named quantities of a model (law or layer parameters such as "
        "cubic.nu_rcp or linear_contact.nu_star, a contraction rule's input such as "
        "contraction.beta), within their ranges, to the frequencies (and amplitudes) of "
        "one or more DEM runs, the model rebuilt at each run's conditions "
        "(scipy.optimize.least_squares; sensitivities by finite differences of the exact "
        "orbit); fitted values with uncertainties, residuals, convergence "
        "(granosc.dem.compare).",
    )
    p.add_argument("directories", metavar="DIR", nargs="+", help="deck directories with their runs' outputs")
    p.add_argument("--model", metavar="MODEL.toml", help="the model file (default: the default scenario)")
    p.add_argument("--scenario", metavar="NAME", help="a registered scenario instead")
    p.add_argument("--free", metavar="NAME", nargs="+", required=True, help="the quantities to fit")
    p.add_argument(
        "--match",
        choices=("start", "amplitude"),
        default="start",
        help="the model's side: the orbit "
        "from its start (frequency and amplitude; default), or the orbit of each run's amplitude "
        "(frequency only)",
    )
    p.add_argument("--frequencies-only", action="store_true", help="fit the frequencies only")
    p.add_argument(
        "--max-evaluations",
        metavar="N",
        type=int,
        default=200,
        help="evaluations of the residuals before the fit is said not to converge (default 200)",
    )
    p.add_argument(
        "--false-alarm",
        metavar="P",
        type=float,
        default=0.01,
        help="probability that pure noise is declared a line (default 0.01)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_fit)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``granosc`` command; returns the exit status.

    A Ctrl-C anywhere in the command ends it with one line and status 130,
    also where Python cannot raise it cleanly (:mod:`granosc.interrupt`).
    Figures are drawn with matplotlib's Agg backend unless ``MPLBACKEND``
    says otherwise: the command writes files and opens no window.
    """
    # read by matplotlib when it is first imported; the library itself chooses no backend
    os.environ.setdefault("MPLBACKEND", "Agg")
    with CTRL_C:
        try:
            return _main(argv)
        except KeyboardInterrupt:  # Ctrl-C while the command is parsed or loads what it needs (outside _main's own)
            return _interrupted()
        except Exception:
            if CTRL_C.seen:  # what a Ctrl-C became while the command was parsed
                return _interrupted()
            raise


def entry() -> None:
    """The ``granosc`` program (console script and ``python -m granosc``):
    :func:`main`, then exit with its status.

    After a Ctrl-C the process ends at once (``os._exit``), its output
    flushed and its files closed by the command: an interrupt that landed
    inside a compiled module's import can leave the interpreter unable to
    finalise cleanly (CPython then aborts, or kills itself with SIGINT,
    instead of exiting 130).
    """
    status = main()
    if CTRL_C.seen:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(status)
    # the objects left (sympy's caches, the model, numpy's) need no collecting on the way out: frozen,
    # the interpreter's last collections skip them (0.09 s of a 0.7 s sweep); atexit handlers still run
    gc.freeze()
    sys.exit(status)


def _interrupted() -> int:
    """Ctrl-C: one line and status 130 (what was pending is cancelled, no file is left half-written)."""
    CTRL_C.acknowledge()  # a second Ctrl-C must not turn this into a traceback
    print(("\r\x1b[K" if sys.stderr.isatty() else "") + "granosc: interrupted", file=sys.stderr)
    return 130


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command in ("analyze", "solve", "bifurcation", "sweep") and not args.model and not args.scenario:
        parser.exit(2, f"granosc: error: {args.command} needs a MODEL.toml (or --scenario NAME)\n")
    if args.command == "sweep" and args.workers is not None:
        from .analysis.pool import WORKERS_PER_CORE, max_workers

        if not 1 <= args.workers <= max_workers():
            parser.exit(
                2,
                f"granosc: error: --workers {args.workers}: expected 1 to {max_workers()} "
                f"({WORKERS_PER_CORE} per core on {os.cpu_count() or 1} cores)\n",
            )
    if args.command == "solve" and args.samples < 2:
        parser.exit(2, f"granosc: error: --samples {args.samples}: expected at least 2\n")
    for option in ("max_points", "max_samples", "memory_points"):  # a limit raised (or lowered) must leave room for one
        if getattr(args, option, None) is not None and not 1 <= getattr(args, option) <= LIMIT_CEILING:
            parser.exit(
                2,
                f"granosc: error: --{option.replace('_', '-')} {clip(getattr(args, option))}: "
                f"expected 1 to {LIMIT_CEILING:.0e}\n",
            )
    try:
        status = args.func(args)
    except KeyboardInterrupt:  # Ctrl-C: what was pending is cancelled, no file is left half-written
        return _interrupted()
    except BaseException as exc:
        if CTRL_C.seen and not isinstance(exc, SystemExit):  # what a Ctrl-C became (an import's ImportError, ...)
            return _interrupted()
        return _failed(exc)
    # a Ctrl-C that a library swallowed still ends the command as interrupted: what it computed after it
    # cannot be vouched for (the files it wrote are whole: every output is written by an atomic rename)
    return _interrupted() if CTRL_C.seen else status


def _failed(exc: BaseException) -> int:
    """The one line and the status of a command that raised ``exc`` (re-raised
    when it is no error of the command's: SystemExit, or a bug under GRANOSC_DEBUG)."""
    if isinstance(exc, GranoscError):
        print(f"granosc: error: {exc}", file=sys.stderr)
        return 2
    if isinstance(exc, BrokenPipeError):
        return 0
    if isinstance(exc, OSError):  # an output file that cannot be written
        print(f"granosc: error: cannot write {exc.filename or 'a file'}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    if isinstance(exc, Exception) and not os.environ.get("GRANOSC_DEBUG"):  # a bug: one line, traceback on request
        print(
            f"granosc: internal error: {type(exc).__name__}: {exc} "
            "(this is a bug; set GRANOSC_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        return 1
    raise exc


if __name__ == "__main__":
    entry()
