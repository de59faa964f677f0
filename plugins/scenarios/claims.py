"""The paper's claims about its two numerical experiments, as checks.

Each function takes a :class:`granosc.analysis.experiment.ExperimentResult` and returns
:class:`granosc.analysis.experiment.Claim` objects stating the claim, its source, and
the numbers that decide it.  Statements are the paper's (Tan, Richard &
Jenkins, section 3) as restated in docs/physics-notes.md.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from granosc import Claim


def _claim(*args, **kwargs) -> Claim:
    """A :class:`granosc.Claim`: granosc's analysis (scipy) is imported with the
    first claim made (``granosc reproduce``), not when the scenarios are
    registered (every command: half a second)."""
    from granosc import Claim

    return Claim(*args, **kwargs)


PAPER_31 = "paper, section 3.1 and fig. 4"
PAPER_32 = "paper, section 3.2 and fig. 6"
CONSISTENCY = "granosc: integration against exact quadrature"


def _ok(curve) -> bool:
    return curve.trajectory is not None and not curve.error


def consistency(result) -> Claim:
    """Every integrated period agrees with the exact quadrature period to 1e-6."""
    diffs = [
        abs(c.trajectory.period_relative_difference)
        for c in result.curves
        if _ok(c) and math.isfinite(c.trajectory.period_relative_difference)
    ]
    failed = [c.label for c in result.curves if not _ok(c)]
    passed = bool(diffs) and max(diffs) < 1e-6 and not failed
    evidence = (
        f"largest |T_integrated/T_exact - 1| = {max(diffs):.2e} over {len(diffs)} curves" if diffs else "no curve"
    )
    if failed:
        evidence += f"; runs that failed: {', '.join(failed)}"
    return _claim(
        "Integrated periods agree with the exact energy-orbit periods (to 1e-6).", CONSISTENCY, passed, evidence
    )


def fig4(result) -> list[Claim]:
    """Claims of the weakly-bumpy-base experiment."""
    curves = [c for c in result.curves if _ok(c)]
    law = result.curves[0].model.laws[0]
    local_max = float(law.values["nu_max"])
    below = [c for c in curves if float(c.model.nu0) < local_max]
    above = [c for c in curves if float(c.model.nu0) > local_max]
    claims = []

    small = [c for c in below if c.trajectory.amplitude <= 2 * abs(c.nu1) and c.trajectory.nu_max < local_max]
    claims.append(
        _claim(
            f"Below the local maximum ({local_max:g}) a small perturbation gives a small oscillation "
            "inside the random branch.",
            PAPER_31,
            bool(below) and len(small) == len(below),
            "; ".join(
                f"{c.label}: amplitude {c.trajectory.amplitude:.3g} (start |nu1| {abs(c.nu1):.3g}), "
                f"range {c.trajectory.nu_min:.4f}-{c.trajectory.nu_max:.4f}"
                for c in below
            )
            or "no such curve",
        )
    )

    saddle = [c for c in above if any(abs(nu - float(c.model.nu0)) < 1e-9 and k == "saddle" for nu, k in c.equilibria)]
    claims.append(
        _claim(
            "Past the local maximum the steady state is the unstable root nu_b.",
            PAPER_31,
            bool(above) and len(saddle) == len(above),
            "; ".join(
                f"nu0 = {float(c.model.nu0):.3f}: equilibria " + ", ".join(f"{nu:.4f} {k}" for nu, k in c.equilibria)
                for c in above[::2]
            )
            or "no such curve",
        )
    )

    down = [c for c in above if c.nu1 < 0]
    beyond_a = [
        c for c in down if c.equilibrium("centre", 0) is not None and c.trajectory.nu_min < c.equilibrium("centre", 0)
    ]
    claims.append(
        _claim(
            "There, a small decrease gives a large excursion up to and beyond nu_a.",
            PAPER_31,
            bool(down) and len(beyond_a) == len(down),
            "; ".join(
                f"{c.label}: nu_min {c.trajectory.nu_min:.4f} vs nu_a {c.equilibrium('centre', 0):.4f}, "
                f"amplitude {c.trajectory.amplitude:.3g}"
                for c in down
            )
            or "no such curve",
        )
    )

    up = [c for c in above if c.nu1 > 0]
    beyond_c = [
        c for c in up if c.equilibrium("centre", 1) is not None and c.trajectory.nu_max > c.equilibrium("centre", 1)
    ]
    claims.append(
        _claim(
            "A small increase is attracted to nu_c in the ordered state (and swings to and beyond it).",
            PAPER_31,
            bool(up) and len(beyond_c) == len(up),
            "; ".join(
                f"{c.label}: nu_max {c.trajectory.nu_max:.4f} vs nu_c {c.equilibrium('centre', 1):.4f}" for c in up
            )
            or "no such curve",
        )
    )
    claims.append(consistency(result))
    return claims


def fig6(result) -> list[Claim]:
    """Claims of the strongly-bumpy-base experiment (any reading)."""
    curves = sorted((c for c in result.curves if _ok(c)), key=lambda c: c.value)
    freqs = [c.trajectory.frequency_hz for c in curves]
    amps = [c.trajectory.amplitude for c in curves]
    names = [c.label for c in curves]
    claims = [
        _claim(
            "Increasing the particle stiffness gives a higher oscillation frequency.",
            PAPER_32,
            len(curves) > 1 and all(b > a for a, b in itertools.pairwise(freqs)),
            ", ".join(f"{n}: {f:.4g} Hz" for n, f in zip(names, freqs, strict=True)),
        ),
        _claim(
            "Increasing the particle stiffness gives a smaller oscillation amplitude.",
            PAPER_32,
            len(curves) > 1 and all(b < a for a, b in itertools.pairwise(amps)),
            ", ".join(f"{n}: {a:.4g}" for n, a in zip(names, amps, strict=True)),
        ),
        _claim(
            "The frequencies are close to those of the DEM simulations of Richard et al.",
            PAPER_32,
            None,
            "not checkable here: the paper gives no DEM frequency values; computed "
            + ", ".join(f"{f:.4g} Hz" for f in freqs),
        ),
    ]
    per_period = []
    for c in curves:
        tr = c.trajectory
        n = sum(tr.crossings.values())
        periods = tr.duration / tr.period if math.isfinite(tr.period) else math.nan
        per_period.append((c.label, n, periods))
    twice = all(abs(n - 2 * p) <= 2 for _, n, p in per_period if math.isfinite(p)) and bool(per_period)
    claims.append(
        _claim(
            "The orbit crosses the chain boundary twice per period (chains form and break each cycle).",
            PAPER_32 + " (chains formed and broken)",
            twice,
            "; ".join(f"{label}: {n} crossings in {p:.2f} periods" for label, n, p in per_period),
        )
    )
    claims.append(consistency(result))
    return claims
