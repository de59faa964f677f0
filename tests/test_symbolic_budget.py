"""Symbolic work is bounded and reports progress (issue 8, item 4).

The composition of the issue: a van der Waals equation of state in volume
fraction, ``p = rho_s T0 (nu/(1 - b nu) - a nu^2)`` with ``a`` symbolic, plus
``linear_contact`` with ``K`` symbolic, on a layer whose every quantity is a
symbol (``nu0`` included).  It gave nothing after 20 minutes (``solve``
checking Cardano roots); it must now finish, its closed forms must agree with
the numeric analysis once values are put in, a slow step must be cut short
by ``timeout`` with what was derived and a clear message (or the numeric
analysis when every parameter has a number), and the steps must be reported.

Symbols are taken from the law objects (``law.values["a"]``), never rebuilt
from names, so that the tests do not depend on how granosc names them.
"""

from __future__ import annotations

import io
import itertools
import math
import signal
import sys
import threading
import time
import types
import warnings

import pytest
import sympy as sp

import granosc
from granosc import symbols
from granosc.analysis.equilibria import analyse
from granosc.model.budget import (
    KEEP_LINE_AFTER,
    SYMBOLIC_TIMEOUT,
    Budget,
    BudgetExceeded,
    ProgressStep,
    SymbolicTimeoutWarning,
)
from granosc.model.calculus import antiderivative
from granosc.symbols import nu
from granosc.testing import registered

from .vdw import plugin, vdw_spec

#: The time given to the item-4 composition in CI, s: generous (it takes
#: about 15 s on a shared 2-core machine), so that only a hang fails.
GENEROUS_TIMEOUT = 120.0
#: The b of the vdW law: its pole 1/b = 1.11 lies outside 0 < nu < 1, so
#: the law is regular on the whole range and nu0 may stay symbolic.
B_VALUE = 0.9
#: Where the chains start.
NU_STAR = 0.6
#: Agreement of the closed forms, evaluated at 40 digits, with the numeric
#: analysis: volume fractions absolutely, omega^2 relatively.
NU_TOL = 1e-10
OMEGA2_RTOL = 1e-9
#: An imaginary part below this (evaluated at 40 digits) is rounding of a
#: real root written with I (Cardano's casus irreducibilis).
IMAG_TOL = 1e-20
#: The small budget of the tests that must run out of time, s: room for the quick steps
#: they must finish (the vdW branch) under coverage's tracing on a loaded machine, where
#: 1 s was not enough; the slowed step (SLOW_STEP) still runs far past it.
SMALL_TIMEOUT = 4.0
#: How long the deliberately slow step would run if nothing cut it short, s
#: (bounded, so that a broken interruption fails the test instead of hanging it).
SLOW_STEP = 60.0

VDW = vdw_spec("vdw")

NUMERIC_LAYER = dict(d=0.4e-3, rho_s=2500.0, g=9.81, phi=math.radians(17.5), H0=0.016, T0=1.92308e-5)


def _plugin():
    return plugin(VDW, module="test_plugin_symbolic_budget")


@pytest.fixture(scope="module")
def vdw_registered():
    with registered(_plugin(), "symbolic_budget"):
        yield


def _item4_laws():
    vdw = granosc.law("vdw", b=B_VALUE, symbolic=True)  # a symbolic
    chain = granosc.law("linear_contact", nu_star=NU_STAR, symbolic=True)  # K symbolic
    return vdw, chain


@pytest.fixture(scope="module")
def item4(vdw_registered):
    """The item-4 composition and its symbolic analysis (once: ~15 s)."""
    vdw, chain = _item4_laws()
    model = granosc.Model(vdw + chain, granosc.Layer.symbolic())
    steps: list[ProgressStep] = []
    t = time.perf_counter()
    analysis = analyse(model, symbolic=True, timeout=GENEROUS_TIMEOUT, progress=steps.append)
    print(f"item-4 symbolic composition: {time.perf_counter() - t:.1f} s")  # shown with -s; not asserted
    return types.SimpleNamespace(model=model, analysis=analysis, steps=steps, vdw=vdw, chain=chain)


def test_item4_composition_completes_with_closed_forms(item4):
    analysis = item4.analysis
    assert analysis.mode == "symbolic" and analysis.incomplete == ()
    # both branches, each in both cases of where nu0 lies (the chains act at nu0 or not)
    assert {b["lower"] for b in analysis.branches} == {0.0, NU_STAR}
    conditions = [e.condition or "" for e in analysis.equilibria]
    assert any(c.endswith(f"nu0 < {NU_STAR}") for c in conditions)
    assert any(c.endswith(f"nu0 >= {NU_STAR}") for c in conditions)
    # nu = nu0 is a root of the branch that holds nu0, found as a factor
    at_nu0 = [e for e in analysis.equilibria if e.nu == symbols.nu0]
    assert sorted(e.branch for e in at_nu0) == ["vdw", "vdw+linear_contact"]
    a, K = item4.vdw.values["a"], item4.chain.values["K"]
    assert all(e.nu.free_symbols <= {a, K, *symbols.LAYER_SYMBOLS.values()} for e in analysis.equilibria)


def _numeric_model(a, K, nu0):
    laws = granosc.law("vdw", a=a, b=B_VALUE) + granosc.law("linear_contact", K=K, nu_star=NU_STAR)
    return granosc.Model(laws, granosc.Layer(nu0=nu0, **NUMERIC_LAYER))


def _holds(condition: str | None, values: dict) -> bool:
    """Whether the case of the steady state (the last clause, on nu0) holds at ``values``."""
    if not condition:
        return True
    case = condition.split(" and ")[-1]
    if not case.startswith("nu0"):
        return True  # no case: only the branch bounds, checked on the value itself
    return bool(sp.sympify(case, locals={"nu0": symbols.nu0}).subs(values))


def _substituted(analysis, values):
    """The symbolic equilibria at ``values``: (nu, omega^2), real, on their branch, in their case."""
    bounds = {"+".join(b["laws"]): (b["lower"], b["upper"]) for b in analysis.branches}
    out = []
    for e in analysis.equilibria:
        z = complex(sp.N(sp.sympify(e.nu).subs(values), 40))
        lo, hi = bounds[e.branch]
        if abs(z.imag) < IMAG_TOL and lo <= z.real < hi and _holds(e.condition, values):
            out.append((z.real, complex(sp.N(sp.sympify(e.omega_squared).subs(values), 40)).real))
    return sorted(out)


@pytest.mark.parametrize(
    "a, K, nu0",
    [
        (5.0, 1.0, 0.55),  # nu0 below the chains: a saddle at nu0, a centre on the chains
        (8.0, 0.5, 0.4),
        (5.0, 0.05, 0.3),
        (0.5, 10.0, 0.2),  # weak attraction: nu0 a centre, nothing on the chains
        (3.0, 1e4, 0.65),  # nu0 on the chains
        (12.0, 2e5, 0.62),
        (1.0, 1e3, 0.7),
    ],
)
def test_item4_closed_forms_agree_with_numeric_analysis(item4, a, K, nu0):
    values = {
        item4.vdw.values["a"]: a,
        item4.chain.values["K"]: K,
        symbols.nu0: nu0,
        **{symbols.LAYER_SYMBOLS[k]: v for k, v in NUMERIC_LAYER.items()},
    }
    values = {k: sp.Rational(repr(v)) for k, v in values.items()}  # exact: the closed forms evaluated, not rounded
    symbolic = _substituted(item4.analysis, values)
    numeric = _numeric_model(a, K, nu0).equilibria(symbolic=False).equilibria
    assert len(symbolic) == len(numeric) >= 1
    for (x, w2), e in zip(symbolic, numeric, strict=True):
        assert x == pytest.approx(e.nu, abs=NU_TOL)
        assert w2 == pytest.approx(e.omega_squared, rel=OMEGA2_RTOL)
        assert (w2 > 0) == (e.kind == "centre")


def test_item4_progress_reports_every_step(item4):
    steps = item4.steps
    names = [s.step for s in steps]
    assert names[0] == "branches of p1"
    for branch in ("vdw", "vdw+linear_contact"):
        for case in (f"nu0 >= {NU_STAR}", f"nu0 < {NU_STAR}"):
            assert f"branch {branch} where {case}: roots" in names
            assert f"branch {branch} where {case}: root 1/3" in names
    assert [s.index for s in steps[:-1]] == list(range(1, len(steps)))
    assert all(s.task == "symbolic equilibria" for s in steps)
    assert all(later.elapsed >= earlier.elapsed for earlier, later in itertools.pairwise(steps))
    assert steps[-1].done and not any(s.done for s in steps[:-1])
    assert "done" in steps[-1].text() and "symbolic equilibria [" in steps[1].text()


# -- the budget: a slow step is cut short --------------------------------------------------


def _slow_roots(monkeypatch, slow_when):
    """Make ``sympy.roots`` slow (a busy loop of real Python work, up to
    SLOW_STEP s) for the polynomials ``slow_when`` picks; others as usual."""
    real_roots = sp.roots

    def roots(poly, *args, **kwargs):
        if slow_when(poly):
            end = time.monotonic() + SLOW_STEP
            while time.monotonic() < end:
                sum(range(1000))
        return real_roots(poly, *args, **kwargs)

    monkeypatch.setattr(sp, "roots", roots)


def _partly_symbolic_model():
    """vdW with a symbolic and chains with K symbolic on a numeric layer: two branches, quick."""
    vdw, chain = _item4_laws()
    return granosc.Model(vdw + chain, granosc.Layer(nu0=0.55, **NUMERIC_LAYER)), chain.values["K"]


def test_slow_step_hits_the_timeout_with_a_partial_result(vdw_registered, monkeypatch):
    model, K = _partly_symbolic_model()
    complete = analyse(model, symbolic=True, progress=False)
    _slow_roots(monkeypatch, lambda poly: K in poly.free_symbols)  # the chain branch only
    t = time.monotonic()
    with pytest.warns(SymbolicTimeoutWarning) as caught:
        partial = analyse(model, symbolic=True, timeout=SMALL_TIMEOUT, progress=False)
    assert time.monotonic() - t < SLOW_STEP  # interrupted, not waited for
    message = str(caught[0].message)
    assert "out of time" in message and f"symbolic_timeout = {SMALL_TIMEOUT:g} s" in message
    assert "branch vdw+linear_contact: roots" in message and "timeout=" in message
    assert partial.mode == "symbolic"
    assert partial.incomplete == ("branch vdw+linear_contact (cut short)",)
    assert partial.to_dict()["incomplete"] == list(partial.incomplete)
    # what was derived is kept: the vdW branch, exactly as in the complete analysis
    derived = [e for e in complete.equilibria if e.branch == "vdw"]
    assert derived and list(partial.equilibria) == derived
    assert len(complete.equilibria) > len(partial.equilibria)
    # the timer and handler are put back
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    assert signal.getsignal(signal.SIGALRM) in (signal.SIG_DFL, None)


def test_a_partial_result_is_not_kept_as_the_model_s_analysis(vdw_registered, monkeypatch):
    model, K = _partly_symbolic_model()
    with monkeypatch.context() as patch:
        _slow_roots(patch, lambda poly: K in poly.free_symbols)
        with pytest.warns(SymbolicTimeoutWarning):
            partial = model.equilibria(symbolic=True, timeout=SMALL_TIMEOUT, progress=False)
    assert partial.incomplete
    complete = model.equilibria(symbolic=True, progress=False)
    assert complete.incomplete == () and len(complete.equilibria) > len(partial.equilibria)
    assert model.equilibria(symbolic=True) is complete  # a complete analysis is kept


def test_out_of_time_while_finding_the_branches(vdw_registered, monkeypatch):
    """The first step, the laws' singularities (sympy's continuous_domain), cut short:
    nothing derived, said so."""
    import granosc.model.singularities as singularities

    real = singularities.continuous_domain

    def slow(*args, **kwargs):
        _busy(SLOW_STEP)
        return real(*args, **kwargs)

    monkeypatch.setattr(singularities, "continuous_domain", slow)
    vdw = granosc.law("vdw", b=0.85, symbolic=True)  # a b of its own: no cached singularities
    model = granosc.Model(vdw, granosc.Layer.symbolic())
    with pytest.warns(
        SymbolicTimeoutWarning,
        match=r"branches of p1: not done .*0 equilibria derived, not solved: "
        r"the branches of p1 \(every equilibrium\)",
    ):
        result = analyse(model, symbolic=True, timeout=SMALL_TIMEOUT, progress=False)
    assert result.equilibria == () and result.incomplete == ("the branches of p1 (every equilibrium)",)
    assert result.model == {}  # describing the model needs the singularities that ran out of time


def test_numeric_fallback_when_every_parameter_has_a_number(vdw_registered, monkeypatch):
    model = _numeric_model(5.0, 1.0, 0.55)
    _slow_roots(monkeypatch, lambda poly: True)
    with pytest.warns(
        SymbolicTimeoutWarning, match="every parameter has a number, so the equilibria are the numeric analysis's"
    ):
        result = analyse(model, symbolic=True, timeout=SMALL_TIMEOUT, progress=False)
    assert result.mode == "numeric"
    assert result.equilibria == model.equilibria(symbolic=False).equilibria


def test_in_a_worker_thread_the_deadline_is_checked_between_steps(vdw_registered, monkeypatch):
    """No signal outside the main thread: the step that runs past the deadline
    ends, and the next one is not started."""
    model, _K = _partly_symbolic_model()
    calls = []
    real_roots = sp.roots

    def roots(poly, *args, **kwargs):
        calls.append(poly)
        time.sleep(2 * SMALL_TIMEOUT)  # past the deadline, uninterrupted
        return real_roots(poly, *args, **kwargs)

    monkeypatch.setattr(sp, "roots", roots)
    out = {}

    def work():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out["result"] = analyse(model, symbolic=True, timeout=SMALL_TIMEOUT, progress=False)
        out["warnings"] = [w.message for w in caught]

    thread = threading.Thread(target=work)
    thread.start()
    thread.join()
    assert len(calls) == 1  # the first branch's roots ran to their end; nothing after
    assert out["result"].incomplete == ("branch vdw (cut short)", "branch vdw+linear_contact (not reached)")
    assert any(isinstance(w, SymbolicTimeoutWarning) for w in out["warnings"])


def test_no_timeout_means_no_limit(vdw_registered):
    model, _ = _partly_symbolic_model()
    result = analyse(model, symbolic=True, timeout=None, progress=False)
    assert result.incomplete == () and result.equilibria
    assert "incomplete" not in result.to_dict()  # a complete analysis's data as before
    assert SYMBOLIC_TIMEOUT == 30.0  # the documented default


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), "soon", [30]])
def test_bad_timeout_is_one_clear_error(vdw_registered, bad):
    model, _ = _partly_symbolic_model()
    with pytest.raises(
        granosc.ParameterError,
        match=r"symbolic_timeout = .*: expected a number of seconds > 0, "
        r"or None for no limit",
    ):
        analyse(model, symbolic=True, timeout=bad)


# -- the budget itself -----------------------------------------------------------------------------


def _busy(seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        sum(range(1000))


def test_budget_interrupts_a_sympy_call_and_restores_the_handler(vdw_registered):
    """The call of the issue: ``solve`` on the chain branch of the item-4
    composition ran for more than 20 minutes (its checksol simplifies
    Cardano's roots); the budget stops it."""
    vdw, chain = _item4_laws()
    branch = granosc.Model(vdw + chain, granosc.Layer.symbolic()).branches[-1]
    previous = signal.getsignal(signal.SIGALRM)
    budget = Budget(0.5, progress=False)
    with pytest.raises(BudgetExceeded, match=r"solve: not done after 0\.\d s \(symbolic_timeout = 0\.5 s\)"):
        with budget.step("solve"):
            sp.solve(branch.p1, nu)
    assert budget.expired
    assert signal.getsignal(signal.SIGALRM) is previous
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    with pytest.raises(BudgetExceeded):  # past the deadline, a new step does not start
        with budget.step("next"):
            raise AssertionError("a step past the deadline ran")


def test_budget_exceeded_passes_through_except_exception():
    """sympy catches Exception in places; the interruption is a BaseException."""
    budget = Budget(0.1, progress=False)
    with pytest.raises(BudgetExceeded):
        with budget.step("swallowing"):
            try:
                _busy(SLOW_STEP)
            except Exception:
                pass
            raise AssertionError("the step was not interrupted")


def test_budget_leaves_another_timer_alone():
    """An ITIMER_REAL armed by someone else is not touched: the deadline is
    then checked between steps."""
    fired = []
    previous = signal.signal(signal.SIGALRM, lambda *a: fired.append(1))
    try:
        signal.setitimer(signal.ITIMER_REAL, 100.0)
        budget = Budget(0.05, progress=False)
        with budget.step("first"):
            _busy(0.1)  # not interrupted
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 90.0
        with pytest.raises(BudgetExceeded):
            with budget.step("second"):
                pass
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    assert not fired


def test_nested_steps_share_the_outer_timer():
    budget = Budget(0.2, progress=False)
    with pytest.raises(BudgetExceeded, match="inner"):
        with budget.step("outer"):
            with budget.step("inner"):
                _busy(SLOW_STEP)
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


# -- where progress goes ---------------------------------------------------------------------------


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_on_a_terminal_is_one_line_rewritten(monkeypatch):
    stream = _Terminal()
    monkeypatch.setattr(sys, "stderr", stream)
    budget = Budget(None, task="symbolic equilibria", total=2)
    with budget.step("branch vdw: roots"):
        pass
    with budget.step("branch vdw: root 1/1"):
        pass
    budget.done()
    text = stream.getvalue()
    assert "\n" not in text and "done" not in text  # a quick task wipes its line
    assert "\rsymbolic equilibria [1/2, 0.0 s]: branch vdw: roots\rsymbolic equilibria [2/2" in text
    assert text.endswith("\r" + " " * len("symbolic equilibria [2/2, 0.0 s]: branch vdw: root 1/1") + "\r")
    slow = Budget(None, task="symbolic equilibria")
    slow.start -= 2 * KEEP_LINE_AFTER  # as if it had taken that long
    slow.done()
    assert stream.getvalue()[len(text) :] == f"\rsymbolic equilibria [0, {2 * KEEP_LINE_AFTER:.1f} s]: done\n"


def test_no_progress_where_stderr_is_not_a_terminal(monkeypatch):
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    budget = Budget(None)
    with budget.step("quiet"):
        pass
    budget.done()
    assert stream.getvalue() == ""
    loud = Budget(None, progress=True)  # asked for: written even to a pipe
    loud.start -= 2 * KEEP_LINE_AFTER
    loud.done()
    assert "done" in stream.getvalue()


def test_progress_in_a_notebook_updates_one_output(monkeypatch):
    shown = []

    class Handle:
        def update(self, data, raw):
            shown.append(("update", data["text/plain"]))

    def display(data, raw, display_id):
        assert raw and display_id
        shown.append(("display", data["text/plain"]))
        return Handle()

    kernel_shell = types.SimpleNamespace(kernel=object())
    ipython = types.ModuleType("IPython")
    ipython.get_ipython = lambda: kernel_shell
    ipython_display = types.ModuleType("IPython.display")
    ipython_display.display = display
    ipython.display = ipython_display
    monkeypatch.setitem(sys.modules, "IPython", ipython)
    monkeypatch.setitem(sys.modules, "IPython.display", ipython_display)
    budget = Budget(None, task="symbolic equilibria")
    with budget.step("branch vdw: roots"):
        pass
    budget.done()
    assert [kind for kind, _ in shown] == ["display", "update"]
    assert shown[0][1].startswith("symbolic equilibria [1, ") and shown[0][1].endswith("branch vdw: roots")
    assert shown[1][1].endswith("done")


# -- what the rewrite fixed on the shipped scenarios --------------------------------------------------


def test_fig6_symbolic_mode_gives_the_real_equilibria_only():
    """Two complex Cardano roots of the chain branch were reported as
    equilibria (their float() failed, so they were taken for expressions)."""
    model = granosc.scenario_model("fig6").model
    symbolic = analyse(model, symbolic=True, progress=False).equilibria
    numeric = model.equilibria(symbolic=False).equilibria
    assert len(symbolic) == len(numeric) == 3
    for s_eq, n_eq in zip(sorted(symbolic, key=lambda e: float(sp.re(sp.N(e.nu)))), numeric, strict=True):
        assert complex(sp.N(s_eq.nu)).real == pytest.approx(n_eq.nu, abs=NU_TOL)
        assert s_eq.kind == n_eq.kind


# -- the other slow symbolic step: antiderivatives of the potential ---------------------------------


def test_an_antiderivative_out_of_time_is_left_to_quadrature(monkeypatch):
    s = symbols.s
    integrand = 1 / (1 - sp.Rational(9, 10) * (sp.Rational(1, 2) + s)) - 5 * (sp.Rational(1, 2) + s) ** 2
    exact = antiderivative(integrand, s)
    assert not exact.has(sp.Integral)
    real_integrate = sp.integrate

    def integrate(*args, **kwargs):
        _busy(SLOW_STEP)
        return real_integrate(*args, **kwargs)

    monkeypatch.setattr(sp, "integrate", integrate)
    with pytest.warns(
        SymbolicTimeoutWarning,
        match=r"law vdw: no antiderivative found in time .*symbolic_timeout "
        r"= 0\.2 s.*integrates it numerically",
    ):
        left = antiderivative(integrand, s, timeout=0.2, owner="law vdw")
    assert isinstance(left, sp.Integral)
    at = {s: sp.Rational(1, 10)}
    assert float(left.subs(at).evalf()) == pytest.approx(float(exact.subs(at)), rel=1e-12)


def test_item4_result_prints_and_displays_in_reasonable_time(item4):
    # closed forms of thousands of operations are shown as derived, not
    # re-factored (granosc.display.affordable); a hang here is the failure
    text = str(item4.analysis)
    html = item4.analysis._repr_html_()
    assert "nu0" in text and "$" in html and "**" not in html
