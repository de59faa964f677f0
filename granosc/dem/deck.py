"""A LAMMPS input for a granosc model's chute flow (issue 11, item 1).

:func:`write_deck` writes, into a directory, what a run of LAMMPS needs to
simulate the flow a model describes: Silbert-type chute flow of monodisperse
frictional spheres with Hookean contacts over a bumpy base of frozen grains.
Nothing here starts LAMMPS: ``granosc dem run DIR`` runs the deck, with
progress and resumption (:mod:`granosc.dem.run`), or by hand in its directory
``lmp -in in.chute`` (or ``mpirun -np 2 lmp -in in.chute``).

Files written (the manifest of :class:`granosc.output.files.OutputDir` lists
them, so that a second ``granosc dem deck`` may replace them and nothing else):

``in.chute``
    The LAMMPS input.  Every number a check needs is written literally on
    the command that uses it (``pair_style``, ``timestep``, ``fix ...
    gravity``), and the run's settings as ``variable NAME equal VALUE`` lines
    at the top; :func:`read_deck` reads both back.
``grains.data``
    The grains (a LAMMPS data file, ``atom_style sphere``): type 1 the
    flowing grains, type 2 the frozen base, with their initial velocities.
``deck.json``
    The parameters in SI and reduced units, the seed, the LAMMPS version the
    deck targets and the mappings used, for people and for ``granosc dem
    analyse``/``compare``.

Conventions (where the issue is silent, what the DEM field does)
-----------------------------------------------------------------
Units
    Reduced units inside the deck, ``units lj`` with ``d = m = g = 1``:
    lengths in ``d``, times in ``sqrt(d/g)``, velocities in ``sqrt(g d)``,
    energies in ``m g d``, stiffness in ``m g/d``, damping rates in
    ``sqrt(g/d)``.  A grain of diameter 1 and mass 1 has the density
    ``6/pi`` written in the data file.  ``deck.json`` gives the SI sizes of
    these units for the model's grains.
Contacts
    ``pair_style gran/hooke/history kn kt gamma_n gamma_t mu 1``: the normal
    force ``kn delta - m_eff gamma_n v_n`` on the overlap ``delta`` of a pair
    (LAMMPS's ``pair_gran`` page; Silbert et al., Phys. Rev. E 64, 051302,
    2001), a tangential spring with history and a tangential dashpot, capped
    by Coulomb friction.
    ``kn`` from the model's ``K`` by :func:`dem_normal_stiffness` (the
    paper's ``K`` is per grain deflection, half the overlap, so ``K = 2
    kn``); ``kt = 2/7 kn`` (:data:`TANGENTIAL_STIFFNESS_RATIO`, Silbert's
    choice and LAMMPS's default); ``gamma_n`` from the model's restitution
    ``e`` for a collision of two free grains by :func:`normal_damping`;
    ``gamma_t = gamma_n/2`` (:data:`TANGENTIAL_DAMPING_RATIO`, LAMMPS's
    default); ``mu = 0.5`` (:data:`FRICTION`, Silbert et al. 2001).
    Contacts with a frozen base grain or the floor have ``m_eff = m`` (LAMMPS
    takes the free grain's mass when the other is frozen or a wall), so their
    restitution is lower than ``e`` (0.48 for ``e = 0.6``); ``deck.json``
    states it.
Timestep
    ``dt = t_c / 50`` (:data:`STEPS_PER_CONTACT`), ``t_c`` the duration of a
    collision of two free grains (:func:`contact_duration`).
Geometry
    A box periodic in ``x`` (the flow direction) and ``y``, of a stated
    cross-section (:data:`CROSS_SECTION`, 10 d x 10 d by default), bounded
    below by a frictional floor at ``z = 0`` (``fix wall/gran``, the contact
    law of the grains) and open above (``boundary p p fm``: the top of the
    box follows the highest grain).  Gravity, of magnitude 1, is tilted by
    the inclination: ``fix ... gravity 1.0 vector sin(phi) 0 -cos(phi)``.
Base
    A random monolayer of frozen grains of diameter ``d`` resting on the floor
    (centres at ``z = d/2``), placed by random sequential adsorption with no
    overlap (periodic in ``x`` and ``y``) at the area fraction
    :data:`BASE_AREA_FRACTION` (0.5, near the adsorption's jamming limit
    0.547, so the gaps are smaller than a grain), from a
    ``numpy.random.Generator`` seeded by the deck's seed: the same seed gives
    the same base.  Base grains do not interact with each other (``neigh_modify
    exclude type 2 2``) and are frozen (``fix freeze``, which also makes
    LAMMPS use ``m_eff = m`` against them).
Flowing grains
    As many grains as fill the layer depth ``H0`` at the model's steady volume
    fraction ``nu0`` (``N = nu0 H0 Lx Ly / (pi/6)``: 4584 for fig. 6 on
    10 d x 10 d), started as a loose random packing: a lattice at the volume
    fraction :data:`LOOSE_VOLUME_FRACTION` (0.3), every grain displaced at
    random by up to half the gap between lattice sites (so no two overlap),
    with random velocities (each component normal with standard deviation
    :data:`INITIAL_VELOCITY_SPREAD` ``sqrt(g d)``, less their mean, so
    that the centre of mass starts at rest).  The loose column
    collapses onto the base in the first few ``sqrt(d/g)`` of the
    preparation.
Stages
    A preparation at a steeper inclination (:data:`PREP_ANGLE`, 24 deg) for
    :data:`PREP_TIME` (100 ``sqrt(d/g)``), so that the target angle starts
    from a disordered flowing state (the pilot of issue 11 saw a column
    started from a lattice crystallise into sliding layers); then the target
    inclination for :data:`RUN_TIME` (1000 ``sqrt(d/g)``: some 300-500 to
    settle and 400 more for 20 periods of a line near 0.4 ``sqrt(g/d)``).
    Each stage runs in segments of ``restart_every`` steps, each a ``run N
    upto`` to an absolute step followed by ``write_restart``, alternately
    ``restart.a`` and ``restart.b`` (the one before stays whole while the next
    is written), and a line ``granosc-restart FILE STEP`` on the screen and in
    the log once it is written; ``prepared.restart`` and ``final.restart`` keep
    the state at the end of each stage.
Resuming (``granosc dem run``, :mod:`granosc.dem.run`)
    ``lmp -in in.chute -var resume_from STEP -var restart_file FILE -var
    series_file F1 -var slabs_file F2`` reads the restart file written at the
    end of the segment ending at ``STEP`` instead of ``grains.data``, defines
    the same fixes in the same order (the floor's as ``floor``, so that its
    shear history comes back from the file, as the pair's does), jumps to that
    segment's label and writes its samples to ``F1`` and ``F2`` (a resumed run
    cannot append to the first files; granosc stitches them by step).
    Measured with LAMMPS 29 Sep 2021 (Debian's 20220106), one process: the
    resumed run's series and slabs are the uninterrupted run's byte for byte
    (a 330-grain deck of 20000 steps resumed after each of its segments, in
    both stages, over this base and over one so sparse that grains reach the
    floor: 18 resumes, all identical).  What that takes, each found by a run that differed without
    it: a ``run`` per segment in the uninterrupted run too (a run's setup
    rebuilds the neighbour lists and wraps atoms into the box; rebuilt at other
    steps, the series parted at 1e-7 within 20 steps and by percents within
    2000); ``atom_modify sort 0 0.0`` (with sorting, a resumed run's atoms are
    in another order, and the sums of the series differ in their last bit,
    2.6e-16); and the contact count's computes made again at each segment
    (the occasional neighbour list ``compute contact/atom`` builds for the
    sample ending a segment is kept by LAMMPS across the next setup, which
    renumbers the ghost atoms: the uninterrupted run's coordination was wrong
    for a few samples after a boundary, the resumed run's right).
    ``pair_style`` is given again after ``read_restart``: in a deck without
    the computes made again, with the pair style as the file restored it, a
    contact overlapping by 2e-4 d gave no force in the first step after the
    restart, and given again it went on bit for bit; with them, resumes at 8
    boundaries on two bases were the same with and without it.  With ``mpirun
    -np N`` a resumed run must use the same N (the sums' order follows the
    domains); it was not measured for N > 1 here.
Outputs (every ``sample_every`` steps, :data:`SAMPLE_INTERVAL` = 0.1 ``sqrt(d/g)``)
    ``series.dat`` (``fix ave/time``, one instantaneous sample per row, no
    running average so that the spectrum is not filtered, every number with
    17 significant digits): step, time (as
    ``step*dt``: LAMMPS's own ``time`` starts again from 0 in a run resumed
    by ``read_restart``), the
    centre-of-mass height of the flowing grains (d), their mean velocity
    along the flow (``sqrt(g d)``), their translational and rotational
    kinetic energies per grain (``m g d``) and their mean coordination
    number (``compute contact/atom`` averaged by ``compute reduce``; base
    grains count as contacts, the floor, a wall and no grain, does not).
    ``slabs.dat`` (``compute chunk/atom bin/1d`` + ``fix ave/chunk``): in
    slabs 1 d thick from the floor (``z = 0``) up to ``1.5 (H0 + 1)`` d, the
    number density of flowing grains and their mean velocity along ``x``.
    The volume fraction of a slab is ``nu = (pi/6) n`` (``n`` the number
    density in ``1/d^3``, grains of diameter 1 counted by their centres);
    the slab ``33 d < z < 35 d`` of the paper is the mean of the two slabs
    whose lower faces are 33 and 34 (chunks 34 and 35).
    Restart files every ``restart_every`` steps (:data:`RESTART_INTERVAL` =
    10 ``sqrt(d/g)``), alternately ``restart.a`` and ``restart.b``, and the
    thermo lines of ``log.lammps`` (every ten samples) for progress.

The deck uses only commands of the GRANULAR package that LAMMPS has had
since 2009 (``gran/hooke/history``, ``fix wall/gran hooke/history``); it is
checked against Debian's ``lammps`` 20220106 (:data:`LAMMPS_VERSION`).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, GranoscError, ParameterError, clip, expect_count, expect_real
from ..io.atomic import write_text
from ..units import ReducedUnits, parse_quantity
from .lammps_files import read_text

__all__ = [
    "LAMMPS_VERSION",
    "PAPER_STIFFNESS_PER_OVERLAP",
    "TANGENTIAL_STIFFNESS_RATIO",
    "TANGENTIAL_DAMPING_RATIO",
    "FRICTION",
    "STEPS_PER_CONTACT",
    "PAIR_EFFECTIVE_MASS",
    "WALL_EFFECTIVE_MASS",
    "PREP_ANGLE",
    "PREP_TIME",
    "RUN_TIME",
    "CROSS_SECTION",
    "BASE_AREA_FRACTION",
    "LOOSE_VOLUME_FRACTION",
    "INITIAL_VELOCITY_SPREAD",
    "SAMPLE_INTERVAL",
    "RESTART_INTERVAL",
    "SLAB_WIDTH",
    "SLAB_HEADROOM",
    "read_meta",
    "DEFAULT_SEED",
    "DECK_FILE",
    "DATA_FILE",
    "META_FILE",
    "SERIES_FILE",
    "SLABS_FILE",
    "RESTART_FILES",
    "STAGE_RESTARTS",
    "RESTART_MARKER",
    "SEGMENT_LABEL",
    "segment_ends",
    "restart_file",
    "ContactParameters",
    "ChuteSettings",
    "ChuteSetup",
    "Deck",
    "DeckReadback",
    "dem_normal_stiffness",
    "normal_damping",
    "contact_duration",
    "restitution_of",
    "contact_parameters",
    "bumpy_base",
    "loose_packing",
    "chute_setup",
    "write_deck",
    "read_deck",
]

#: The LAMMPS version the deck is written for and checked against (Debian's ``lammps`` package).
LAMMPS_VERSION = "20220106"

#: The paper's ``K`` per unit of DEM overlap: its ``K`` is per grain
#: deflection, half the overlap of a pair (physics notes, section 4), so
#: ``K = 2 kn`` for the Hookean overlap stiffness ``kn``.
PAPER_STIFFNESS_PER_OVERLAP = 2.0
#: ``kt / kn``: Silbert et al. (2001) and LAMMPS's default for ``Kt = NULL``.
TANGENTIAL_STIFFNESS_RATIO = 2.0 / 7.0
#: ``gamma_t / gamma_n``: LAMMPS's default for ``gamma_t = NULL``.
TANGENTIAL_DAMPING_RATIO = 0.5
#: Coulomb friction coefficient ``mu`` of grain contacts (Silbert et al. 2001).
FRICTION = 0.5
#: Timesteps per collision of two free grains: ``dt = t_c / 50``.
STEPS_PER_CONTACT = 50
#: ``m_eff`` of two free grains of mass ``m`` (in ``m``): ``m m / (m + m)``.
PAIR_EFFECTIVE_MASS = 0.5
#: ``m_eff`` of a free grain against a frozen grain or the floor (in ``m``).
WALL_EFFECTIVE_MASS = 1.0

#: Inclination of the preparation stage, deg.
PREP_ANGLE = 24.0
#: Length of the preparation stage, ``sqrt(d/g)``.
PREP_TIME = 100.0
#: Length of the stage at the target inclination, ``sqrt(d/g)``.
RUN_TIME = 1000.0
#: Side of the periodic cross-section (along ``x`` and ``y``), d.
CROSS_SECTION = 10.0
#: The largest side of the cross-section, d: a bound on typos (10000 d x 10000 d is 1e8 base grains).
MAX_CROSS_SECTION = 1e4
#: Area fraction of the base monolayer (random sequential adsorption; its jamming limit is 0.547).
BASE_AREA_FRACTION = 0.5
#: The adsorption's jamming limit: a base denser than this cannot be built by it.
BASE_JAMMING_LIMIT = 0.547
#: Random positions tried per base grain before the base is given up as too dense.
BASE_TRIES_PER_GRAIN = 2000
#: Volume fraction of the initial loose lattice of flowing grains.
LOOSE_VOLUME_FRACTION = 0.3
#: Standard deviation of each initial velocity component, ``sqrt(g d)``.
INITIAL_VELOCITY_SPREAD = 0.5
#: Time between two output samples, ``sqrt(d/g)``.
SAMPLE_INTERVAL = 0.1
#: Time between two restart files, ``sqrt(d/g)``.
RESTART_INTERVAL = 10.0
#: Thickness of the output slabs, d.
SLAB_WIDTH = 1.0
#: The slabs reach ``SLAB_HEADROOM (H0 + 1)`` above the floor (room for a dilated layer), d.
SLAB_HEADROOM = 1.5
#: The seed of the base and the initial packing when none is given.
DEFAULT_SEED = 11
#: Thermo lines (progress in ``log.lammps``) every this many samples.
THERMO_SAMPLES = 10
#: Clearance between the base's top and the lowest flowing grain at the start, d.
START_CLEARANCE = 0.1
#: Decimals of a degree an angle read back from a gravity vector is rounded to.
ANGLE_DIGITS = 10
#: Neighbour-list skin, d (the usual 0.2 d of granular runs in reduced units).
NEIGHBOR_SKIN = 0.2

DECK_FILE = "in.chute"
DATA_FILE = "grains.data"
META_FILE = "deck.json"
SERIES_FILE = "series.dat"
SLABS_FILE = "slabs.dat"
RESTART_FILES = ("restart.a", "restart.b")
STAGE_RESTARTS = ("prepared.restart", "final.restart")
#: The label of the segment starting at step N is ``step<N>`` (``jump SELF step<N>`` resumes there).
SEGMENT_LABEL = "step"
#: What the deck prints (screen and log) once a segment's restart file is written: ``<marker> FILE STEP``.
RESTART_MARKER = "granosc-restart"
#: The contact count's computes, made again at each segment (see the deck).
CONTACT_COMPUTES = "compute         contacts flow contact/atom\ncompute         coord flow reduce ave c_contacts"

FLOW_TYPE, BASE_TYPE = 1, 2
#: Density of a grain of diameter 1 and mass 1 (reduced units).
UNIT_DENSITY = 6.0 / math.pi
#: Volume of a grain of diameter 1, ``d^3``.
GRAIN_VOLUME = math.pi / 6.0
#: Columns of ``series.dat`` after the step (the names read by ``granosc dem analyse``).
SERIES_COLUMNS = ("time", "z_com", "vx_mean", "ke_per_grain", "erot_per_grain", "coordination")


def _positive(name: str, value: float, unit: str) -> float:
    """``value`` as a float if finite and > 0, else a ParameterError naming it."""
    number = expect_real(name, value)
    if not (math.isfinite(number) and number > 0):
        raise ParameterError(f"{name} = {number:g} ({unit}) is out of range; expected 0 < {name} < inf")
    return number


def _restitution(value: float, name: str = "restitution e") -> float:
    number = expect_real(name, value)
    if not (0.0 < number <= 1.0):
        raise ParameterError(f"{name} = {number:g} is out of range; expected 0 < e <= 1")
    return number


# -- the contact law: the model's K and e -> LAMMPS's kn, kt, gamma_n, gamma_t, dt ----------------------------


def dem_normal_stiffness(K: float, units: ReducedUnits) -> float:
    """The Hookean normal stiffness ``kn`` (``m g/d``) of LAMMPS's
    ``gran/hooke/history`` for a model whose contact stiffness is ``K`` (N/m).

    The paper's ``K`` is per grain deflection: each grain of a pair deflects
    by half the overlap ``delta``, so its force ``K delta/2`` is ``kn delta``
    with ``kn = K / 2`` (:data:`PAPER_STIFFNESS_PER_OVERLAP`).  Reduced by
    ``m g/d`` of the model's grains: ``kn = K / (2 m g/d)``.

    Mind the paper's own quotation: it calls ``K = 2e5 mg/d`` "the DEM
    stiffness of Richard et al.", which is Silbert's ``kn = 2e5``; read with
    its own convention, that DEM run corresponds to a model ``K = 4e5 mg/d``.
    This function applies the convention; give the model the ``K`` you mean.

    Parameters
    ----------
    K : float
        The model's contact stiffness, N/m (the ``K`` of ``linear_contact``).
    units : ReducedUnits
        The model's grains (``d``, ``g``, ``m``).

    Returns
    -------
    float
        ``kn`` in ``m g/d``.

    Raises
    ------
    ParameterError
        ``K`` not a finite number > 0.

    Examples
    --------
    The fig. 6 grains (d = 0.4 mm, rho_s = 2500 kg/m^3, so m = 8.3776e-8 kg
    and m g/d = 2.05460e-3 N/m) with K = 2e5 mg/d = 410.920 N/m: by hand,
    kn = 410.920 / (2 x 2.05460e-3) = 1.0e5 m g/d.

    >>> import math
    >>> grains = ReducedUnits(d=4e-4, g=9.81, m=2500 * math.pi * 4e-4**3 / 6)
    >>> round(dem_normal_stiffness(410.920319089545, grains), 6)  # m g/d
    100000.0
    """
    K = _positive("K", K, "N/m")
    return K / (PAPER_STIFFNESS_PER_OVERLAP * units.stiffness)


def normal_damping(kn: float, restitution: float, m_eff: float = PAIR_EFFECTIVE_MASS) -> float:
    """The normal damping ``gamma_n`` (``sqrt(g/d)``) of LAMMPS's Hookean
    contact that gives the coefficient of restitution ``restitution`` to a
    collision of effective mass ``m_eff`` (``m``).

    LAMMPS's normal force is ``kn delta - m_eff gamma_n v_n`` (``pair_gran``),
    so the overlap obeys ``delta'' + gamma_n delta' + (kn/m_eff) delta = 0``:
    a damped oscillator of natural rate ``w0 = sqrt(kn/m_eff)`` and rate
    ``w = sqrt(w0^2 - gamma_n^2/4)``.  The contact lasts ``t_c = pi / w``
    (the overlap returns to zero; the force may turn slightly attractive at
    the end, as LAMMPS computes it without ``limit_damping``) and the
    grains part with ``e = exp(-gamma_n t_c / 2)`` of their approach speed
    (Schäfer, Dippel & Wolf, J. Phys. I France 6, 5, 1996; Silbert et al.
    2001, eq. 4, with ``m_eff`` folded in as LAMMPS does).  Solved for
    ``gamma_n`` with ``L = -ln e``::

        gamma_n = 2 L w0 / sqrt(pi^2 + L^2)

    Parameters
    ----------
    kn : float
        Normal stiffness, ``m g/d``.
    restitution : float
        Coefficient of normal restitution, ``0 < e <= 1``.
    m_eff : float
        Effective mass of the collision, ``m`` (1/2 for two free grains).

    Returns
    -------
    float
        ``gamma_n``, ``sqrt(g/d)``.

    Raises
    ------
    ParameterError
        ``kn`` or ``m_eff`` not > 0, ``e`` outside (0, 1].

    Examples
    --------
    kn = 1e5 m g/d, e = 0.6, two free grains: L = 0.510826, w0 = sqrt(2e5) =
    447.214, gamma_n = 2 x 0.510826 x 447.214 / sqrt(9.869604 + 0.260943) =
    143.549; Silbert's gamma_n = 50 at kn = 2e5 is e = 0.883.

    >>> round(normal_damping(1e5, 0.6), 3)  # sqrt(g/d)
    143.549
    >>> round(normal_damping(2e5, 0.883132984295725), 9)
    50.0
    """
    kn, m_eff = _positive("kn", kn, "m g/d"), _positive("m_eff", m_eff, "m")
    loss = -math.log(_restitution(restitution))
    return 2.0 * loss * math.sqrt(kn / m_eff) / math.sqrt(math.pi**2 + loss**2)


def contact_duration(kn: float, gamma_n: float, m_eff: float = PAIR_EFFECTIVE_MASS) -> float:
    """How long a Hookean collision lasts, ``t_c = pi / sqrt(kn/m_eff - gamma_n^2/4)``, in ``sqrt(d/g)``.

    Parameters
    ----------
    kn : float
        Normal stiffness, ``m g/d``.
    gamma_n : float
        Normal damping, ``sqrt(g/d)``, below critical (``2 sqrt(kn/m_eff)``).
    m_eff : float
        Effective mass, ``m``.

    Raises
    ------
    ParameterError
        An overdamped contact (no rebound), or values not > 0.

    Examples
    --------
    >>> round(contact_duration(2e5, 50.0), 7)  # sqrt(d/g): Silbert's contact
    0.0049712
    """
    kn, m_eff = _positive("kn", kn, "m g/d"), _positive("m_eff", m_eff, "m")
    rate2 = kn / m_eff - gamma_n**2 / 4.0
    if not rate2 > 0:
        raise ParameterError(
            f"gamma_n = {gamma_n:g} sqrt(g/d) is out of range for kn = {kn:g} m g/d, "
            f"m_eff = {m_eff:g} m; expected gamma_n < {2 * math.sqrt(kn / m_eff):g} (critical)"
        )
    return math.pi / math.sqrt(rate2)


def restitution_of(kn: float, gamma_n: float, m_eff: float = PAIR_EFFECTIVE_MASS) -> float:
    """The coefficient of restitution ``exp(-gamma_n t_c / 2)`` of a Hookean
    collision (the inverse of :func:`normal_damping`).

    Parameters
    ----------
    kn : float
        Normal stiffness, ``m g/d``.
    gamma_n : float
        Normal damping, ``sqrt(g/d)``.
    m_eff : float
        Effective mass, ``m`` (1 for a grain on a frozen grain or the floor).

    Examples
    --------
    >>> gamma_n = normal_damping(1e5, 0.6)
    >>> round(restitution_of(1e5, gamma_n), 12), round(restitution_of(1e5, gamma_n, m_eff=1.0), 4)
    (0.6, 0.4809)
    """
    return math.exp(-gamma_n * contact_duration(kn, gamma_n, m_eff) / 2.0)


@dataclass(frozen=True)
class ContactParameters:
    """The contact law of a deck, in reduced units (``d = m = g = 1``).

    Attributes
    ----------
    kn, kt : float
        Normal and tangential stiffness, ``m g/d``.
    gamma_n, gamma_t : float
        Normal and tangential damping, ``sqrt(g/d)``.
    friction : float
        Coulomb coefficient ``mu``.
    restitution : float
        Restitution of a collision of two free grains (what ``gamma_n`` was made for).
    contact_time : float
        Duration of that collision, ``sqrt(d/g)``.
    timestep : float
        ``contact_time / STEPS_PER_CONTACT``, ``sqrt(d/g)``.

    Examples
    --------
    >>> c = contact_parameters(1e5, 0.6)
    >>> round(c.kt, 3), round(c.gamma_t, 4), round(c.timestep, 9)
    (28571.429, 71.7747, 0.000142341)
    """

    kn: float
    kt: float
    gamma_n: float
    gamma_t: float
    friction: float
    restitution: float
    contact_time: float
    timestep: float

    @property
    def base_restitution(self) -> float:
        """Restitution of a free grain on a frozen base grain or the floor (``m_eff = m``).

        Examples
        --------
        >>> round(contact_parameters(1e5, 0.6).base_restitution, 4)
        0.4809
        """
        return restitution_of(self.kn, self.gamma_n, WALL_EFFECTIVE_MASS)

    def to_dict(self) -> dict[str, float]:
        """The fields and ``base_restitution``, for JSON.

        Examples
        --------
        >>> sorted(contact_parameters(1e5, 0.6).to_dict())[:3]
        ['base_restitution', 'contact_time', 'friction']
        """
        return {**asdict(self), "base_restitution": self.base_restitution}


def contact_parameters(kn: float, restitution: float, friction: float = FRICTION) -> ContactParameters:
    """The whole contact law from ``kn`` (``m g/d``) and the restitution of a
    collision of two free grains: ``kt = 2/7 kn``, ``gamma_n`` by
    :func:`normal_damping`, ``gamma_t = gamma_n / 2``, ``dt = t_c / 50``.

    Parameters
    ----------
    kn : float
        Normal stiffness, ``m g/d`` (:func:`dem_normal_stiffness`).
    restitution : float
        ``0 < e <= 1``.
    friction : float
        Coulomb coefficient, ``>= 0`` (default :data:`FRICTION`).

    Raises
    ------
    ParameterError
        A value out of its range.

    Examples
    --------
    >>> c = contact_parameters(2e5, 0.883132984295725)
    >>> round(c.gamma_n, 6), round(c.contact_time, 7)  # Silbert's gamma_n = 50, t_c
    (50.0, 0.0049712)
    """
    friction = expect_real("friction mu", friction)
    if not (math.isfinite(friction) and friction >= 0):
        raise ParameterError(f"friction mu = {friction:g} is out of range; expected 0 <= mu < inf")
    gamma_n = normal_damping(kn, restitution)
    t_c = contact_duration(kn, gamma_n)
    return ContactParameters(
        kn=float(kn),
        kt=TANGENTIAL_STIFFNESS_RATIO * kn,
        gamma_n=gamma_n,
        gamma_t=TANGENTIAL_DAMPING_RATIO * gamma_n,
        friction=friction,
        restitution=float(restitution),
        contact_time=t_c,
        timestep=t_c / STEPS_PER_CONTACT,
    )


# -- the run's settings and the set-up from a model ---------------------------------------------------------


@dataclass(frozen=True)
class ChuteSettings:
    """How a chute-flow deck is laid out and run (what the model does not say).

    Attributes
    ----------
    angle : float or None
        Target inclination, deg (``None``: the model's ``phi``).
    prep_angle : float
        Inclination of the preparation stage, deg.
    prep_time, run_time : float
        Lengths of the two stages, ``sqrt(d/g)``.
    length, width : float
        The periodic cross-section along ``x`` (the flow) and ``y``, d.
    seed : int
        Seed of the base and the initial packing (``numpy.random.default_rng``).
    base_area_fraction : float
        Area fraction of the base monolayer.
    loose_fraction : float
        Volume fraction of the initial loose lattice.
    sample_interval, restart_interval : float
        Time between output samples and between restart files, ``sqrt(d/g)``.

    Raises
    ------
    ParameterError
        A value out of its range (an angle outside 0 < angle < 90 deg, ...).

    Examples
    --------
    >>> ChuteSettings(angle=19.5).length  # d
    10.0
    >>> ChuteSettings(angle=95.0)
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: angle = 95 deg is out of range; expected 0 < angle < 90 deg
    """

    angle: float | None = None
    prep_angle: float = PREP_ANGLE
    prep_time: float = PREP_TIME
    run_time: float = RUN_TIME
    length: float = CROSS_SECTION
    width: float = CROSS_SECTION
    seed: int = DEFAULT_SEED
    base_area_fraction: float = BASE_AREA_FRACTION
    loose_fraction: float = LOOSE_VOLUME_FRACTION
    sample_interval: float = SAMPLE_INTERVAL
    restart_interval: float = RESTART_INTERVAL

    def __post_init__(self) -> None:
        for name in ("angle", "prep_angle"):
            value = getattr(self, name)
            if value is None and name == "angle":
                continue
            value = expect_real(name, value)
            if not 0 < value < 90:
                raise ParameterError(f"{name} = {value:g} deg is out of range; expected 0 < {name} < 90 deg")
        for name, unit in (
            ("prep_time", "sqrt(d/g)"),
            ("run_time", "sqrt(d/g)"),
            ("sample_interval", "sqrt(d/g)"),
            ("restart_interval", "sqrt(d/g)"),
        ):
            _positive(name, getattr(self, name), unit)
        for name in ("length", "width"):
            value = _positive(name, getattr(self, name), "d")
            # below 2 d a grain meets its own periodic image across the box
            if not 2 <= value < MAX_CROSS_SECTION:
                raise ParameterError(
                    f"{name} = {value:g} d is out of range; expected 2 <= {name} < {MAX_CROSS_SECTION:g} d"
                )
        if expect_count("seed", self.seed) >= 2**63:
            raise ParameterError(f"seed = {self.seed} is out of range; expected a whole number 0 <= seed < 2^63")
        if not 0 < self.base_area_fraction <= BASE_JAMMING_LIMIT:
            raise ParameterError(
                f"base_area_fraction = {self.base_area_fraction:g} is out of range; expected "
                f"0 < base_area_fraction <= {BASE_JAMMING_LIMIT} (random adsorption's jamming limit)"
            )
        if not 0 < self.loose_fraction <= 0.5:  # a lattice denser than 0.5 leaves no room to jitter
            raise ParameterError(
                f"loose_fraction = {self.loose_fraction:g} is out of range; expected 0 < loose_fraction <= 0.5"
            )


@dataclass(frozen=True)
class ChuteSetup:
    """A model's chute flow, ready to be written as a deck.

    Attributes
    ----------
    source, name : str
        The model file (or ``"scenario fig6"``) and its name.
    units : ReducedUnits
        The grains' reduced units (SI sizes of ``d``, ``g``, ``m``).
    rho_s : float
        Grain density, kg/m^3.
    K : float
        The model's contact stiffness (or the one given), N/m.
    depth : float
        Layer depth ``H0``, d.
    nu0 : float
        Steady volume fraction (sets the number of flowing grains).
    angle : float
        Target inclination, deg.
    contact : ContactParameters
        The contact law in reduced units.
    settings : ChuteSettings
        Layout and stages (its ``angle`` resolved).

    Examples
    --------
    >>> import granosc
    >>> setup = chute_setup(granosc.scenario_model("fig6"), ChuteSettings(angle=19.5))
    >>> setup.depth, round(setup.contact.kn, 6), setup.flow_grains  # d, m g/d, -
    (40.0, 100000.0, 4584)
    """

    source: str
    name: str
    units: ReducedUnits
    rho_s: float
    K: float
    depth: float
    nu0: float
    angle: float
    contact: ContactParameters
    settings: ChuteSettings

    @property
    def flow_grains(self) -> int:
        """Flowing grains: ``nu0 H0 Lx Ly / (pi/6)``, rounded.

        Examples
        --------
        >>> import granosc
        >>> chute_setup(granosc.scenario_model("fig6")).flow_grains
        4584
        """
        s = self.settings
        return max(1, round(self.nu0 * self.depth * s.length * s.width / GRAIN_VOLUME))

    def to_dict(self) -> dict[str, Any]:
        """The set-up in SI and reduced units, for ``deck.json``.

        Examples
        --------
        >>> import granosc
        >>> chute_setup(granosc.scenario_model("fig6")).to_dict()["si"]["d"]  # m
        0.0004
        """
        u = self.units
        c = self.contact
        return {
            "model": {"source": self.source, "name": self.name},
            "seed": self.settings.seed,
            "si": {
                "d": u.d,
                "g": u.g,
                "m": u.m,
                "rho_s": self.rho_s,
                "H0": self.depth * u.d,
                "K": self.K,
                "kn": c.kn * u.stiffness,
                "kt": c.kt * u.stiffness,
                "gamma_n": c.gamma_n / u.time,
                "gamma_t": c.gamma_t / u.time,
                "timestep": c.timestep * u.time,
                "contact_time": c.contact_time * u.time,
                "angle": math.radians(self.angle),
                "prep_angle": math.radians(self.settings.prep_angle),
                "unit_of_length": u.d,
                "unit_of_time": u.time,
                "unit_of_stiffness": u.stiffness,
                "unit_of_energy": u.m * u.g * u.d,
            },
            "reduced": {
                "K": self.K / u.stiffness,
                **c.to_dict(),
                "depth": self.depth,
                "nu0": self.nu0,
                "angle_deg": self.angle,
                "flow_grains": self.flow_grains,
                **{k: v for k, v in asdict(self.settings).items() if k not in ("angle", "seed")},
            },
            "units": {
                "length": "d",
                "time": "sqrt(d/g)",
                "stiffness": "m g/d",
                "damping": "sqrt(g/d)",
                "energy": "m g d",
                "velocity": "sqrt(g d)",
                "angles": "deg",
            },
        }


def _model_restitution(model) -> float | None:
    """The model's restitution: ``[flow] e`` (the relations' ``e``), else the one law parameter ``e``."""
    given = model.layer.relation_parameters.get("e")
    if given is not None:
        return float(given)
    try:
        q = model.quantity("e", role="restitution")
    except GranoscError:
        return None
    return float(q.value(model))


def chute_setup(
    model_file, settings: ChuteSettings | None = None, *, stiffness: Any = None, restitution: float | None = None
) -> ChuteSetup:
    """The chute flow of a model file: its grains, depth, steady volume
    fraction, inclination, contact stiffness ``K`` and restitution ``e``.

    Parameters
    ----------
    model_file : granosc.io.modelfile.ModelFile
        What :func:`granosc.load_model` or :func:`granosc.scenario_model` gives.
    settings : ChuteSettings, optional
        Layout and stages (default: :class:`ChuteSettings` with the model's
        inclination).
    stiffness : float or str, optional
        ``K`` instead of the model's (N/m, or a string with a unit such as
        ``"2e4 mg/d"``): needed where no law of the model has a ``K``.
    restitution : float, optional
        ``e`` instead of the model's ``[flow] e`` (or its one law with an ``e``).

    Raises
    ------
    ParameterError
        No ``K`` or ``e`` in the model and none given, a value out of range,
        a quantity left symbolic.

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6")
    >>> setup = chute_setup(fig6, ChuteSettings(angle=20.5), stiffness="2e4 mg/d")
    >>> round(setup.contact.kn, 6), setup.angle, setup.contact.restitution
    (10000.0, 20.5, 0.6)
    >>> chute_setup(granosc.scenario_model("fig4"))
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: scenario fig4: no law has a contact stiffness K; give one (--stiffness '2e5 mg/d')
    """
    model, units, source = model_file.model, model_file.units, model_file.source
    settings = settings or ChuteSettings()
    if units is None:
        raise ParameterError(f"{source}: the model's grains (d, rho_s, g) are not all given; a deck needs them")
    values = {}
    for name in ("d", "rho_s", "g", "H0", "nu0", "phi"):
        value = model.number(name)
        if value is None:
            raise ParameterError(
                f"{source}: the layer quantity {name} is not given (or left symbolic); a deck needs it"
            )
        values[name] = value
    if stiffness is None:
        try:
            q = model.quantity("K", role="contact stiffness")
        except GranoscError:
            raise ParameterError(
                f"{source}: no law has a contact stiffness K; give one (--stiffness '2e5 mg/d')"
            ) from None
        try:
            K = float(q.value(model))
        except TypeError:
            raise ParameterError(f"{source}: {q.name} is left symbolic; give a value (--stiffness)") from None
    else:
        K = _positive("stiffness K", parse_quantity(stiffness, "N/m", name="stiffness K", reduced=units), "N/m")
    e = _model_restitution(model) if restitution is None else restitution
    if e is None:
        raise ParameterError(f"{source}: the model gives no restitution e; give one (--restitution 0.6)")
    angle = settings.angle if settings.angle is not None else math.degrees(values["phi"])
    settings = replace(settings, angle=angle)
    contact = contact_parameters(dem_normal_stiffness(K, units), _restitution(e))
    return ChuteSetup(
        source=source,
        name=model_file.name or source,
        units=units,
        rho_s=values["rho_s"],
        K=K,
        depth=values["H0"] / values["d"],
        nu0=values["nu0"],
        angle=angle,
        contact=contact,
        settings=settings,
    )


# -- the grains: a bumpy base and a loose packing -----------------------------------------------------------


def bumpy_base(length: float, width: float, area_fraction: float, rng: np.random.Generator) -> np.ndarray:
    """Centres ``(x, y)`` (d) of a random monolayer of grains of diameter 1
    on a periodic ``length x width`` area: random sequential adsorption, no
    two closer than 1 (periodic images included), ``round(area_fraction L W
    / (pi/4))`` grains.

    Parameters
    ----------
    length, width : float
        The periodic area, d.
    area_fraction : float
        Fraction of the area the grains' cross-sections cover (at most 0.547).
    rng : numpy.random.Generator
        Where the positions come from (the same generator state, the same base).

    Raises
    ------
    ParameterError
        When :data:`BASE_TRIES_PER_GRAIN` random tries per grain did not place them all.

    Examples
    --------
    >>> base = bumpy_base(10.0, 10.0, 0.5, np.random.default_rng(1))
    >>> base.shape
    (64, 2)
    """
    count = max(1, round(area_fraction * length * width / (math.pi / 4)))
    grid = _BaseGrid(length, width, count)
    tries = 0
    while grid.placed < count:
        if tries > BASE_TRIES_PER_GRAIN * count:
            raise ParameterError(
                f"base_area_fraction = {area_fraction:g}: random adsorption placed {grid.placed} of "
                f"{count} base grains in {tries} tries on {length:g} d x {width:g} d; "
                "expected a smaller fraction"
            )
        candidates = rng.random((BASE_BATCH, 2)) * grid.box
        tries += BASE_BATCH
        # in the order drawn, each must clear those accepted before it (also those of this batch)
        for c in candidates[grid.clear(candidates)]:
            if grid.placed == count:
                break
            if grid.clear(c[None, :])[0]:
                grid.add(c)
    return grid.centres[:count]


#: Random positions drawn at once by :func:`bumpy_base`.
BASE_BATCH = 256


class _BaseGrid:
    """The base grains placed so far, binned in cells of side at most
    ``1/sqrt(2)`` d, so that a cell holds at most one centre and a grain
    within 1 d of a point is in one of the few cells around it (the check is
    local: a 100 d x 100 d base takes a second, not minutes)."""

    def __init__(self, length: float, width: float, count: int):
        self.box = np.array([length, width])
        self.cells = np.array([math.ceil(length * math.sqrt(2)), math.ceil(width * math.sqrt(2))])
        self.side = self.box / self.cells
        self.reach = np.ceil(1.0 / self.side).astype(int)  # cells to look at on either side
        self.owner = np.full(tuple(self.cells), -1)
        self.centres = np.empty((count, 2))
        self.placed = 0

    def _cell(self, points: np.ndarray) -> np.ndarray:
        return np.minimum((points / self.side).astype(int), self.cells - 1)

    def clear(self, points: np.ndarray) -> np.ndarray:
        """Whether each point is at least 1 d from every grain placed (nearest periodic images)."""
        ok = np.ones(len(points), dtype=bool)
        cell = self._cell(points)
        for dx in range(-self.reach[0], self.reach[0] + 1):
            for dy in range(-self.reach[1], self.reach[1] + 1):
                owner = self.owner[(cell[:, 0] + dx) % self.cells[0], (cell[:, 1] + dy) % self.cells[1]]
                near = np.flatnonzero(owner >= 0)
                gap = points[near] - self.centres[owner[near]]
                gap -= self.box * np.round(gap / self.box)  # nearest periodic image
                ok[near[np.einsum("ij,ij->i", gap, gap) < 1.0]] = False
        return ok

    def add(self, point: np.ndarray) -> None:
        i, j = self._cell(point[None, :])[0]
        self.owner[i, j] = self.placed
        self.centres[self.placed] = point
        self.placed += 1


def loose_packing(
    count: int, length: float, width: float, bottom: float, fraction: float, rng: np.random.Generator
) -> np.ndarray:
    """Centres ``(x, y, z)`` (d) of ``count`` grains of diameter 1 in a loose
    random packing above ``bottom``: a lattice of volume fraction ``fraction``
    that fits the periodic cross-section (looser where the cross-section fits
    too few sites for it: the layers are never closer than the cubic spacing
    ``(pi/6/fraction)^(1/3)``), layers filled from the bottom (the top
    layer's sites chosen at random), each grain moved at random by up to half
    the gap between sites along each axis, so that no two overlap.

    Parameters
    ----------
    count : int
        Grains.
    length, width : float
        The periodic cross-section, d.
    bottom : float
        The lowest centre, d (the jitter moves it up by at most the gap).
    fraction : float
        Volume fraction of the lattice (at most 0.5).
    rng : numpy.random.Generator
        Where the jitter and the top layer's sites come from.

    Examples
    --------
    >>> xyz = loose_packing(100, 4.0, 4.0, 1.6, 0.3, np.random.default_rng(1))
    >>> xyz.shape, bool(xyz[:, 2].min() >= 1.6)
    ((100, 3), True)
    """
    side = (GRAIN_VOLUME / fraction) ** (1 / 3)  # the cubic lattice's spacing at that fraction
    nx, ny = max(1, math.floor(length / side)), max(1, math.floor(width / side))
    ax, ay = length / nx, width / ny
    # layers spaced to keep the fraction, but never closer than the cubic spacing (a cross-section that fits
    # few sites leaves them wide apart in x and y, and the layers would touch): then the lattice is looser
    az = max(GRAIN_VOLUME / (fraction * ax * ay), side)
    # each axis's own half gap: sites that differ along an axis stay at least 1 apart along it
    jitter = (np.array([ax, ay, az]) - 1.0) / 2.0
    per_layer = nx * ny
    layers = math.ceil(count / per_layer)
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(layers), indexing="ij")
    sites = np.column_stack([(i.ravel() + 0.5) * ax, (j.ravel() + 0.5) * ay, bottom + jitter[2] + k.ravel() * az])
    sites = sites[np.lexsort((sites[:, 1], sites[:, 0], sites[:, 2]))]
    full, rest = divmod(count, per_layer)
    chosen = sites[: full * per_layer]
    if rest:
        top = sites[full * per_layer : (full + 1) * per_layer]
        chosen = np.vstack([chosen, top[np.sort(rng.choice(per_layer, rest, replace=False))]])
    return chosen + rng.uniform(-jitter, jitter, size=chosen.shape)  # jitter broadcast per axis


@dataclass(frozen=True)
class _Layout:
    """The grains and the box of a deck (reduced units)."""

    base: np.ndarray  # (n, 3)
    flow: np.ndarray  # (N, 3)
    velocities: np.ndarray  # (N, 3)
    box: tuple[float, float, float, float, float, float]


def _layout(setup: ChuteSetup) -> _Layout:
    s = setup.settings
    rng = np.random.default_rng(s.seed)  # one generator, drawn in this order: base, packing, velocities
    xy = bumpy_base(s.length, s.width, s.base_area_fraction, rng)
    base = np.column_stack([xy, np.full(len(xy), 0.5)])  # resting on the floor z = 0
    flow = loose_packing(setup.flow_grains, s.length, s.width, 1.5 + START_CLEARANCE, s.loose_fraction, rng)
    velocities = rng.normal(0.0, INITIAL_VELOCITY_SPREAD, size=flow.shape)
    velocities -= velocities.mean(axis=0)  # no net drift: the column's centre of mass starts at rest
    top = float(flow[:, 2].max()) + 1.0
    return _Layout(base=base, flow=flow, velocities=velocities, box=(0.0, s.length, 0.0, s.width, 0.0, top))


# -- the files ----------------------------------------------------------------------------------------------


def _g(x: float) -> str:
    """A number as LAMMPS reads it back exactly (``repr`` of the float)."""
    return repr(float(x))


def _data_text(setup: ChuteSetup, layout: _Layout) -> str:
    xlo, xhi, ylo, yhi, zlo, zhi = layout.box
    n_base, n_flow = len(layout.base), len(layout.flow)
    lines = [
        f"LAMMPS data file: granosc dem deck, {setup.name}, seed {setup.settings.seed}",
        "",
        f"{n_base + n_flow} atoms",
        "2 atom types",
        "",
        f"{_g(xlo)} {_g(xhi)} xlo xhi",
        f"{_g(ylo)} {_g(yhi)} ylo yhi",
        f"{_g(zlo)} {_g(zhi)} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    density = _g(UNIT_DENSITY)
    # flowing grains first (ids 1..N), then the base
    for i, (x, y, z) in enumerate(layout.flow, start=1):
        lines.append(f"{i} {FLOW_TYPE} 1.0 {density} {_g(x)} {_g(y)} {_g(z)}")
    for i, (x, y, z) in enumerate(layout.base, start=n_flow + 1):
        lines.append(f"{i} {BASE_TYPE} 1.0 {density} {_g(x)} {_g(y)} {_g(z)}")
    lines += ["", "Velocities", ""]
    for i, (vx, vy, vz) in enumerate(layout.velocities, start=1):
        lines.append(f"{i} {_g(vx)} {_g(vy)} {_g(vz)} 0.0 0.0 0.0")
    for i in range(n_flow + 1, n_flow + n_base + 1):
        lines.append(f"{i} 0.0 0.0 0.0 0.0 0.0 0.0")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class _Steps:
    prep: int  # the step the preparation ends at
    total: int  # the step the run ends at
    sample: int  # steps between samples
    restart: int  # steps between restart files


def _steps(setup: ChuteSetup) -> _Steps:
    s, dt = setup.settings, setup.contact.timestep
    sample = max(1, round(s.sample_interval / dt))
    # stage ends on a sample, so that every stage's last state is in the series
    prep = sample * math.ceil(s.prep_time / dt / sample)
    total = prep + sample * math.ceil(s.run_time / dt / sample)
    restart = sample * max(1, round(s.restart_interval / dt / sample))
    return _Steps(prep=prep, total=total, sample=sample, restart=restart)


def _gravity(angle_deg: float) -> str:
    phi = math.radians(angle_deg)
    return f"vector {_g(math.sin(phi))} 0.0 {_g(-math.cos(phi))}"


def segment_ends(prep_steps: int, total_steps: int, restart_every: int) -> tuple[int, ...]:
    """The steps a deck's segments end at (each ends with a restart file): every
    multiple of ``restart_every`` below ``total_steps``, the end of the
    preparation and the end of the run, in order.  A run resumes from one of
    them, and the uninterrupted run starts a new ``run`` (with its neighbour
    list rebuild) at each of them too, so both rebuild at the same steps.

    Examples
    --------
    >>> segment_ends(250, 600, 100)
    (100, 200, 250, 300, 400, 500, 600)
    """
    ends = set(range(restart_every, total_steps, restart_every)) | {prep_steps, total_steps}
    return tuple(sorted(e for e in ends if 0 < e <= total_steps))


def restart_file(index: int) -> str:
    """The restart file the ``index``-th segment (from 0) ends by writing: they
    alternate, so that the one before is whole while the next is written.

    Examples
    --------
    >>> [restart_file(i) for i in range(3)]
    ['restart.a', 'restart.b', 'restart.a']
    """
    return RESTART_FILES[index % len(RESTART_FILES)]


def _deck_text(setup: ChuteSetup, layout: _Layout, steps: _Steps) -> str:
    from .. import __version__

    c, s = setup.contact, setup.settings
    contact = f"{_g(c.kn)} {_g(c.kt)} {_g(c.gamma_n)} {_g(c.gamma_t)} {_g(c.friction)} 1"
    pair = f"pair_style      gran/hooke/history {contact}\npair_coeff      * *"
    slab_top = math.ceil(SLAB_HEADROOM * (setup.depth + 1.0))
    prep_gravity = f"fix             tilt flow gravity 1.0 {_gravity(s.prep_angle)}"
    gravity = f"fix             tilt flow gravity 1.0 {_gravity(setup.angle)}"
    segments = []
    start = 0
    for index, end in enumerate(segment_ends(steps.prep, steps.total, steps.restart)):
        lines = [f"label           {SEGMENT_LABEL}{start}"]
        if start > 0:
            # a fresh occasional neighbour list for the contact count: the one built for the sample at the
            # end of the previous segment has the ghost atoms that run's setup has just renumbered
            lines += ["uncompute       coord", "uncompute       contacts", CONTACT_COMPUTES]
        if start == steps.prep:
            lines += ["", "# stage 2: the target inclination", "unfix           tilt", gravity]
        lines += [f"run             {end} upto", f"write_restart   {restart_file(index)}"]
        if end == steps.prep:
            lines.append(f"write_restart   {STAGE_RESTARTS[0]}")
        if end == steps.total:
            lines.append(f"write_restart   {STAGE_RESTARTS[1]}")
        lines.append(f'print           "{RESTART_MARKER} {restart_file(index)} {end}"')
        segments.append("\n".join(lines))
        start = end
    return (
        f"""\
# granosc dem deck: chute flow of {setup.name} ({setup.source})
# written by granosc {__version__} for LAMMPS {LAMMPS_VERSION} (GRANULAR package); run in this directory:
#   granosc dem run .   (progress, resumable)   or   lmp -in {DECK_FILE}   or   mpirun -np 2 lmp -in {DECK_FILE}
# reduced units: d = m = g = 1 (lengths in d, times in sqrt(d/g), stiffness in m g/d);
# the conventions are those of granosc.dem.deck, the parameters in SI are in {META_FILE}.
# Resumable: lmp -in {DECK_FILE} -var resume_from STEP -var restart_file FILE -var series_file F1 -var slabs_file F2
# goes on from a restart file written at the end of the segment that ends at STEP (what granosc dem run does).

variable        seed equal {s.seed}
variable        H0 equal {_g(setup.depth)}
variable        nu0 equal {_g(setup.nu0)}
variable        angle equal {_g(setup.angle)}
variable        prep_angle equal {_g(s.prep_angle)}
variable        prep_steps equal {steps.prep}
variable        total_steps equal {steps.total}
variable        sample_every equal {steps.sample}
variable        restart_every equal {steps.restart}
variable        thermo_every equal {steps.sample * THERMO_SAMPLES}
# set on the command line (-var) to resume; these defaults start from {DATA_FILE}
variable        resume_from index 0
variable        restart_file index {RESTART_FILES[0]}
variable        series_file index {SERIES_FILE}
variable        slabs_file index {SLABS_FILE}

units           lj
atom_style      sphere
dimension       3
boundary        p p fm
newton          off
comm_modify     vel yes
processors      * * 1
if "${{resume_from}} > 0" then "jump SELF resume"
read_data       {DATA_FILE}
group           flow type {FLOW_TYPE}
group           base type {BASE_TYPE}
# kn kt gamma_n gamma_t mu dampflag: kn = K/2 of the model (m g/d), kt = 2/7 kn, gamma_n for e = {_g(c.restitution)}
{pair}
jump            SELF settings
label           resume
read_restart    ${{restart_file}}
# again after read_restart: in a deck without the contact computes made again at each segment, with the pair
# style as the restart file restored it, LAMMPS 2021 lost a contact in the first step (a pair overlapping by
# 2e-4 d gave no force); given again, the run went on bit for bit (as it does without it in this deck)
{pair}
label           settings

neighbor        {_g(NEIGHBOR_SKIN)} bin
neigh_modify    delay 0 every 1 check yes exclude type {BASE_TYPE} {BASE_TYPE}
# no sorting of atoms in memory: a resumed run keeps the order of the restart file, and sums (xcm, ke) in
# another order differ in their last bit
atom_modify     sort 0 0.0
timestep        {_g(c.timestep)}

fix             integrate flow nve/sphere
fix             freeze base freeze
# the floor's shear history is kept in restart files (fix ID floor) and given back to this fix
fix             floor flow wall/gran hooke/history {contact} zplane 0.0 NULL

# outputs: every sample_every steps one instantaneous sample (all 17 digits, so that runs compare bit for bit)
variable        t equal step*dt
variable        zcm equal xcm(flow,z)
variable        vx equal vcm(flow,x)
compute         ke_flow flow ke
compute         erot_flow flow erotate/sphere
variable        ke equal c_ke_flow/count(flow)
variable        erot equal c_erot_flow/count(flow)
{CONTACT_COMPUTES}
fix             series all ave/time ${{sample_every}} 1 ${{sample_every}} v_t v_zcm v_vx v_ke v_erot c_coord &
                format " %.17g" file ${{series_file}}
compute         slabs flow chunk/atom bin/1d z 0.0 {_g(SLAB_WIDTH)} bound z 0.0 {slab_top} discard yes units box
fix             slabs flow ave/chunk ${{sample_every}} 1 ${{sample_every}} slabs density/number vx file ${{slabs_file}}

thermo_style    custom step time v_zcm v_vx v_ke c_coord
thermo          ${{thermo_every}}
thermo_modify   flush yes

# stage 1: preparation at the steeper inclination (a disordered flowing state)
{prep_gravity}
if "${{resume_from}} > {steps.prep}" then "unfix tilt" "{gravity}"
if "${{resume_from}} > 0" then "jump SELF {SEGMENT_LABEL}${{resume_from}}"

# segments of restart_every steps, each a run to an absolute step and a restart file (a resumed run rebuilds
# its neighbour lists where the uninterrupted one does: at the start of each segment)
"""
        + "\n\n".join(segments)
        + "\n"
    )


def _meta(setup: ChuteSetup, layout: _Layout, steps: _Steps) -> dict[str, Any]:
    from .. import __version__

    meta = setup.to_dict()
    meta["reduced"].update(base_grains=len(layout.base), box=list(layout.box))
    meta.update(
        granosc=__version__,
        lammps={
            "version": LAMMPS_VERSION,
            "package": "GRANULAR",
            "pair_style": "gran/hooke/history",
            "command": f"lmp -in {DECK_FILE}",
        },
        steps={
            "prep_end": steps.prep,
            "total": steps.total,
            "sample_every": steps.sample,
            "restart_every": steps.restart,
        },
        mapping={
            "stiffness": f"kn = K / ({PAPER_STIFFNESS_PER_OVERLAP:g} m g/d): the paper's K is per grain deflection "
            "(half the pair's overlap), twice the DEM overlap stiffness",
            "tangential_stiffness": "kt = 2/7 kn",
            "damping": "gamma_n = 2 L sqrt(kn/m_eff) / sqrt(pi^2 + L^2), L = -ln e, m_eff = m/2 (two free grains): "
            "e = exp(-gamma_n t_c/2), t_c = pi / sqrt(kn/m_eff - gamma_n^2/4), for LAMMPS's "
            "F_n = kn delta - m_eff gamma_n v_n",
            "tangential_damping": "gamma_t = gamma_n / 2",
            "friction": f"mu = {setup.contact.friction:g} (Silbert et al. 2001)",
            "timestep": f"dt = t_c / {STEPS_PER_CONTACT}",
            "volume_fraction": "nu = (pi/6) n, n the number density of a slab in slabs.dat (1/d^3)",
        },
        outputs={
            "series": {"file": SERIES_FILE, "columns": ["step", *SERIES_COLUMNS]},
            "slabs": {
                "file": SLABS_FILE,
                "slab_width": SLAB_WIDTH,
                "columns": ["chunk", "coord", "count", "density_number", "vx"],
            },
            "restarts": list(RESTART_FILES),
            "stage_restarts": list(STAGE_RESTARTS),
        },
        resume={
            "segment_ends": list(segment_ends(steps.prep, steps.total, steps.restart)),
            "marker": f"{RESTART_MARKER} FILE STEP (printed once a segment's restart file is written)",
            "command": f"lmp -in {DECK_FILE} -var resume_from STEP -var restart_file FILE "
            "-var series_file F1 -var slabs_file F2 (granosc dem run does it, and stitches F1, F2 "
            f"into {SERIES_FILE}, {SLABS_FILE} by step)",
        },
    )
    return meta


@dataclass(frozen=True)
class Deck:
    """A deck written by :func:`write_deck`.

    Attributes
    ----------
    directory : pathlib.Path
        Where it is (run LAMMPS there).
    files : tuple of pathlib.Path
        ``in.chute``, ``grains.data``, ``deck.json``.
    setup : ChuteSetup
        What it simulates.
    base_grains, flow_grains : int
        Grains of the base and of the flowing layer.
    prep_steps, total_steps : int
        The steps the preparation and the whole run end at.
    sample_every, restart_every : int
        Steps between output samples and between restart files.

    Examples
    --------
    >>> import granosc, tempfile
    >>> deck = write_deck(chute_setup(granosc.scenario_model("fig6"), ChuteSettings(angle=19.5)), tempfile.mkdtemp())
    >>> [f.name for f in deck.files], deck.flow_grains, deck.base_grains
    (['in.chute', 'grains.data', 'deck.json'], 4584, 64)
    """

    directory: Path
    files: tuple[Path, ...]
    setup: ChuteSetup
    base_grains: int
    flow_grains: int
    prep_steps: int
    total_steps: int
    sample_every: int
    restart_every: int

    def to_dict(self) -> dict[str, Any]:
        """For JSON (``granosc dem deck --json``).

        Examples
        --------
        >>> import granosc, tempfile
        >>> deck = write_deck(chute_setup(granosc.scenario_model("fig6")), tempfile.mkdtemp())
        >>> deck.to_dict()["total_steps"] > deck.to_dict()["prep_steps"]
        True
        """
        return {
            "directory": str(self.directory),
            "files": [str(f) for f in self.files],
            **self.setup.to_dict(),
            "base_grains": self.base_grains,
            "flow_grains": self.flow_grains,
            "prep_steps": self.prep_steps,
            "total_steps": self.total_steps,
            "sample_every": self.sample_every,
            "restart_every": self.restart_every,
        }


def write_deck(setup: ChuteSetup, out, *, force: bool = False, inputs=()) -> Deck:
    """Write the LAMMPS deck of ``setup`` into the directory ``out``.

    Parameters
    ----------
    setup : ChuteSetup
        From :func:`chute_setup`.
    out : str or path-like
        The directory (created if needed); it may hold only files granosc
        wrote there, unless ``force``.
    force : bool
        Write into a directory holding other files (a LAMMPS run's outputs).
    inputs : iterable of paths
        Files never written over (the model file).

    Returns
    -------
    Deck

    Raises
    ------
    ParameterError
        ``out`` is a file, or holds files granosc did not write (without ``force``).

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> where = pathlib.Path(tempfile.mkdtemp()) / "deck"
    >>> deck = write_deck(chute_setup(granosc.scenario_model("fig6"), ChuteSettings(angle=19.5)), where)
    >>> read_deck(where / "in.chute").angle  # deg
    19.5
    """
    from ..output.files import OutputDir

    layout = _layout(setup)
    steps = _steps(setup)
    directory = OutputDir(out, force=force, inputs=inputs)
    files = []
    for name, text in (
        (DECK_FILE, _deck_text(setup, layout, steps)),
        (DATA_FILE, _data_text(setup, layout)),
        (META_FILE, json.dumps(_meta(setup, layout, steps), indent=2, allow_nan=False) + "\n"),
    ):
        files.append(write_text(directory.file(name), text))
    directory.finish()
    return Deck(
        directory=Path(out),
        files=tuple(files),
        setup=setup,
        base_grains=len(layout.base),
        flow_grains=len(layout.flow),
        prep_steps=steps.prep,
        total_steps=steps.total,
        sample_every=steps.sample,
        restart_every=steps.restart,
    )


# -- reading a deck back ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DeckReadback:
    """What :func:`read_deck` finds in a deck granosc wrote (reduced units).

    Attributes
    ----------
    kn, kt, gamma_n, gamma_t, friction : float
        The ``pair_style gran/hooke/history`` coefficients.
    tangential_damping : bool
        Its ``dampflag``.
    floor : tuple of float
        The coefficients of the floor's ``fix wall/gran`` (kn, kt, gamma_n, gamma_t, mu, dampflag).
    timestep : float
        ``sqrt(d/g)``.
    prep_angle, angle : float
        The inclinations of the two stages, deg, from their gravity vectors
        (rounded to :data:`ANGLE_DIGITS` decimals).
    depth, nu0 : float
        ``H0`` (d) and the steady volume fraction.
    seed : int
        The seed of the base and the packing.
    box : tuple of float
        ``xlo xhi ylo yhi zlo zhi`` of the data file, d.
    base : numpy.ndarray
        Centres of the base grains, ``(n, 3)``, d.
    flow : numpy.ndarray
        Initial centres of the flowing grains, ``(N, 3)``, d.
    flow_grains : int
        Flowing grains in the data file.
    prep_steps, total_steps, sample_every, restart_every : int
        The run's step counts.
    resumable : bool
        Whether the deck has the resume branch of :func:`write_deck` (decks
        written before it had none: ``granosc dem run`` refuses them).

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> where = pathlib.Path(tempfile.mkdtemp())
    >>> _ = write_deck(chute_setup(granosc.scenario_model("fig6"), ChuteSettings(angle=19.5)), where)
    >>> back = read_deck(where / "in.chute")
    >>> round(back.kn, 6), back.depth, back.box[1]
    (100000.0, 40.0, 10.0)
    """

    kn: float
    kt: float
    gamma_n: float
    gamma_t: float
    friction: float
    tangential_damping: bool
    floor: tuple[float, ...]
    timestep: float
    prep_angle: float
    angle: float
    depth: float
    nu0: float
    seed: int
    box: tuple[float, ...]
    base: np.ndarray = field(repr=False, compare=False)
    flow: np.ndarray = field(repr=False, compare=False)
    flow_grains: int = 0
    prep_steps: int = 0
    total_steps: int = 0
    sample_every: int = 0
    restart_every: int = 0
    resumable: bool = False

    @property
    def segment_ends(self) -> tuple[int, ...]:
        """The steps its segments end at, each with a restart file (:func:`segment_ends`)."""
        return segment_ends(self.prep_steps, self.total_steps, self.restart_every)


def _angle(tokens: list[str], where: str) -> float:
    """The inclination (deg) of ``fix ID group gravity 1.0 vector gx gy gz``."""
    try:
        at = tokens.index("vector")
        gx, _, gz = (float(t) for t in tokens[at + 1 : at + 4])
    except (ValueError, IndexError):
        raise ConfigError(f"{where}: a gravity fix granosc did not write: {clip(' '.join(tokens))}") from None
    # the sine and cosine written carry the angle to about 1e-15; rounding at 1e-10 deg gives back the number given
    return round(math.degrees(math.atan2(gx, -gz)), ANGLE_DIGITS)


def _data_file(path: Path) -> tuple[tuple[float, ...], np.ndarray, np.ndarray]:
    """Box, base centres and flowing grains' centres of a data file :func:`write_deck` wrote."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    box: list[float] = []
    for axis in "xyz":
        match = re.search(rf"^(\S+) (\S+) {axis}lo {axis}hi$", text, re.M)
        if match is None:
            raise ConfigError(f"{path}: no '{axis}lo {axis}hi' line; not a data file granosc dem deck wrote")
        box += [float(match.group(1)), float(match.group(2))]
    try:
        atoms = text.split("Atoms # sphere", 1)[1].split("Velocities", 1)[0]
    except IndexError:
        raise ConfigError(f"{path}: no 'Atoms # sphere' section; not a data file granosc dem deck wrote") from None
    rows = np.array([line.split() for line in atoms.strip().splitlines()], dtype=float)
    return tuple(box), rows[rows[:, 1] == BASE_TYPE][:, 4:7], rows[rows[:, 1] == FLOW_TYPE][:, 4:7]


def read_deck(path) -> DeckReadback:
    """Read back the parameters of a deck :func:`write_deck` wrote (only
    that: this is no LAMMPS parser).  ``path`` is ``in.chute`` or its directory.

    Parameters
    ----------
    path : str or path-like
        The deck (``in.chute``) or the directory holding it.

    Raises
    ------
    ConfigError
        No such file, or a file that is not such a deck.

    Examples
    --------
    >>> import granosc, tempfile
    >>> where = tempfile.mkdtemp()
    >>> _ = write_deck(chute_setup(granosc.scenario_model("fig6"), ChuteSettings(angle=20.5, seed=3)), where)
    >>> back = read_deck(where)
    >>> back.angle, back.prep_angle, back.seed, len(back.base)  # deg, deg, -, -
    (20.5, 24.0, 3, 64)
    """
    path = Path(path)
    if path.is_dir():
        path = path / DECK_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such deck") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read: {exc}") from None
    variables: dict[str, str] = {}
    pair: list[str] | None = None
    floor: list[str] | None = None
    angles: list[float] = []
    timestep: float | None = None
    data: Path | None = None
    # '&' continues a command on the next line
    for raw in text.replace("&\n", " ").splitlines():
        tokens = raw.split("#", 1)[0].split()
        if not tokens:
            continue
        head = tokens[0]
        if head == "variable" and len(tokens) == 4 and tokens[2] == "equal":
            variables[tokens[1]] = tokens[3]
        elif head == "pair_style" and tokens[1:2] == ["gran/hooke/history"]:
            pair = tokens[2:]
        elif head == "fix" and len(tokens) > 3 and tokens[3] == "wall/gran":
            floor = tokens[5:11]
        elif head == "fix" and len(tokens) > 3 and tokens[3] == "gravity":
            angles.append(_angle(tokens, str(path)))
        elif head == "timestep":
            timestep = float(tokens[1])
        elif head == "read_data":
            data = path.parent / tokens[1]
    needed = {"pair_style gran/hooke/history": pair, "fix wall/gran": floor, "timestep": timestep, "read_data": data}
    missing = [name for name, value in needed.items() if value is None]
    if len(angles) != 2:
        missing.append("two gravity fixes (preparation, target)")
    for name in ("H0", "nu0", "seed", "prep_steps", "total_steps", "sample_every", "restart_every"):
        if name not in variables:
            missing.append(f"variable {name}")
    if missing:
        raise ConfigError(f"{path}: not a deck granosc dem deck wrote (no {', '.join(missing)})")
    assert pair is not None and floor is not None and timestep is not None and data is not None  # none missing
    try:
        kn, kt, gamma_n, gamma_t, mu = (float(t) for t in pair[:5])
        damp = int(pair[5])
        floor_values = tuple(float(t) for t in floor)
        numbers = {k: float(v) for k, v in variables.items() if k in ("H0", "nu0")}
        counts = {k: int(variables[k]) for k in ("seed", "prep_steps", "total_steps", "sample_every", "restart_every")}
    except (ValueError, IndexError):
        raise ConfigError(f"{path}: a number granosc did not write in its pair_style, wall/gran or variables") from None
    box, base, flow = _data_file(data)
    return DeckReadback(
        kn=kn,
        kt=kt,
        gamma_n=gamma_n,
        gamma_t=gamma_t,
        friction=mu,
        tangential_damping=damp == 1,
        floor=floor_values,
        timestep=timestep,
        prep_angle=angles[0],
        angle=angles[1],
        depth=numbers["H0"],
        nu0=numbers["nu0"],
        seed=counts["seed"],
        box=box,
        base=base,
        flow=flow,
        flow_grains=len(flow),
        prep_steps=counts["prep_steps"],
        total_steps=counts["total_steps"],
        sample_every=counts["sample_every"],
        restart_every=counts["restart_every"],
        resumable=_RESUME_BRANCH.search(text) is not None,
    )


#: The resume branch of a deck :func:`write_deck` writes (an older deck has none).
_RESUME_BRANCH = re.compile(r"^variable\s+resume_from\s+index\s+0\s*$.*^label\s+resume\s*$", re.M | re.S)


def read_meta(directory, pick):
    """What ``pick`` takes from the ``deck.json`` of the deck in ``directory``
    (``pick(meta)``, ``meta`` the parsed file), or one :class:`ConfigError`
    naming the fault: no such directory, no ``deck.json``, not JSON, or a
    number ``pick`` needs that is absent or not a number.  The one reader of
    a deck's numbers for :mod:`granosc.dem.analyse` and :mod:`granosc.dem.compare`.

    Parameters
    ----------
    directory : str or path-like
        A directory ``granosc dem deck`` wrote.
    pick : callable
        Takes the parsed ``deck.json`` (a dict) and returns what the caller needs.

    Examples
    --------
    >>> read_meta("/nonexistent", lambda meta: meta["si"]["d"])
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: /nonexistent: no such directory; expected a deck granosc dem deck wrote
    """
    directory = Path(directory)
    path = directory / META_FILE
    if not directory.is_dir():
        raise ConfigError(f"{directory}: no such directory; expected a deck granosc dem deck wrote")
    if not path.is_file():
        raise ConfigError(f"{directory}: no {META_FILE}; expected a directory granosc dem deck wrote")
    text = read_text(path)
    try:
        return pick(json.loads(text))
    except json.JSONDecodeError as exc:
        raise ConfigError(
            f"{path}: not JSON ({exc.msg}, line {exc.lineno}); expected the deck.json granosc dem deck wrote"
        ) from None
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ConfigError(
            f"{path}: no usable {clip(exc)} in it; expected the deck.json granosc dem deck wrote"
        ) from None
