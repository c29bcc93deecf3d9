"""The cooling system's diagnosis model: bond graph and temporal causal graph.

Reconstruction of the testbed of Manders et al. (2000, Sec. III) after the
research note ``cooling_model.md`` Sec. 4 (the original bond graph of Feenstra
et al. is not available).  Hydraulic bond graph (effort = piezometric gauge
pressure, flow = volume flow):

* ``1_E`` (flow ``Q_e``): Se:Hpump, R:Rpump, R:Rhose_lo, R:Rblock, R:Rthermo
  (modulated by the wax temperature), I:Ipump;
* ``0_P1`` (effort ``P1``): the upper-hose leak as a flow source ``Leak_up``
  with parameter Rleak_up (nominally closed: an R = infinity whose flow does not
  depend on P1 to first order, so it is a source, as in cooling_model.md 4.3);
  ``1_UH`` (flow ``Q_uh``): R:Rhose_up;
* ``0_TOP`` (effort ``P_top``): C:Crad (air pocket, its effort also rises with
  the coolant temperatures: thermal expansion), R:Rleak_rad;
* ``1_RO`` (flow ``Q_ro``): I:Irad_out, R:Rrad;
* ``0_LH`` (effort ``P2``): C:Chose_lo, R:Rleak.

Thermal pseudo bond graph (effort = temperature above ambient, flow = heat
rate): ``0_M`` (``T_m``: Cm, Sf:Qin, R:Gme), ``1_J`` (R:Gj) to ``0_B``
(``T_b`` = T2: Cb), ``0_TH`` (``T_th`` = T1: Cth, R:Gth), ``0_R`` (``T_r``:
Cr, R:Grad), wax ``0_W`` (``T_wax``: Cwax).  Couplings: advection sources
MSf ``q_adv_b``, ``q_adv_th``, ``q_adv_r`` modulated by the flows ``Q_e``,
``Q_uh`` and the temperatures (signs from the nominal T_r < T_b, T_th > T_r),
the wax heat flow modulated by ``T_b - T_wax``, Rthermo modulated by
``T_wax`` (hotter wax opens the valve: -1) and the air-pocket pressure by
every coolant temperature (+1).

**Which storage elements are fast.**  Storage elements whose time constant is
below the 0.02 s sample time cannot be resolved by the sensors and are taken
to zero in the diagnosis model (Mosterman's parametrized causality; the paper's
Sec. V: "a parameter change that results in transients with dynamic effects
exceeding the measurement bandwidth ... should correspond to a structural
change in the model").  From the nominal parameters (:data:`TIME_CONSTANTS`,
incremental resistances 2 k Q at Q = 0.53 L/s): Ipump / R_E = 12.6 ms and
Chose_lo * R_E = 17.5 ms are below 20 ms; Irad_out / Rrad = 94 ms, the thermal
capacities (>= 0.57 s) and Crad are resolved.  ``fast='auto'`` (default)
therefore removes Chose_lo and Ipump.  With only Chose_lo fast (the "hybrid"
TCG of cooling_model.md 4.2) P1 cannot jump under Rleak-, so the large leak's
'?' on P1 would refute the true fault; with full causality (``fast=()``)
neither pressure can jump.

**Defaults of** :func:`cooling_model` **and why** (checked with the real pipeline
on every testbed scenario, seeds 0-2): ``fast='auto'`` (above);
``negligible='auto'`` drops the flow -> housing-advection edge
``Q_e -> q_adv_th`` (gain rho*cp*(T_b - T_th), 0.17 K: its sign is not what
T1 sees; diagnosis.md a.2); ``lag=True`` (3 s thermocouples);
``expansion='mean'`` (thermal expansion through the coolant's mean
temperature, below); ``faults='paper'``.

**Thermal expansion through the mean coolant temperature.**  The air pocket
depends on the coolant temperatures only through their volume-weighted mean
T_bar = sum_i V_i T_i / V (cooling_model.md 3.3: V_air = V_air_cold - q_top -
beta V (T_bar - T_fill)).  Summing the storages Cb, Cth, Cr of the thermal
pseudo bond graph (:meth:`~transcend_lab.model.bondgraph.BondGraph.add_aggregate`),
rho cp V dT_bar/dt = q_j - q_thl - q_rej + (q_adv_b + q_adv_th + q_adv_r),
and the advection terms telescope: rho cp [Q_e (T_r - T_b) + Q_e (T_b - T_th)
+ Q_uh (T_th - T_r)] = 0 (Q_uh = Q_e with the upper-hose leak closed; equal
rho cp).  So ``T_bar`` is a node with integrating edges from the boundary heat
flows only (q_j +, q_thl -, q_rej -) and one instantaneous edge T_bar -> P_top
(+, +2.1 kPa/K).  Separate edges T_b, T_th, T_r -> P_top cannot see the
cancellation: a flow change cools the block coolant and warms the radiator
coolant with the mean unchanged, and the opposite-signed paths give spurious
'.' (with ``expansion=True`` Rhose_up- survives the large leak).

``expansion='mean'`` is the default on physical grounds; on the testbed
(pipeline, seeds 0-2) it keeps the same faults as the earlier
``('T_r',)``: 33 of 39 (``False``: 30, fan_failure 0/3), the large leak exactly
{Irad_out+, Rleak-} in 20/20 seeds and the small leak with Rleak- in 20/20.

Examples
--------
>>> tcg = cooling_model()
>>> sorted(tcg.measurements.items())
[('P1', 'P1'), ('P2', 'P2'), ('T1', 'T1m'), ('T2', 'T2m')]
>>> from transcend_lab.diagnosis.signatures import predict_signatures
>>> {m: str(s) for m, s in predict_signatures(tcg, 'Rleak-', order=2).items()}
{'P1': '-..', 'P2': '-..', 'T1': '000', 'T2': '00+'}
"""

from __future__ import annotations

from collections.abc import Iterable

from .bondgraph import BondGraph
from .tcg import TemporalCausalGraph

__all__ = ["cooling_bond_graph", "cooling_model", "TIME_CONSTANTS", "FAULT_PARAMETERS",
           "SAMPLE_TIME", "PAPER_FAULTS", "COUPLING_DELTA_T", "NEGLIGIBLE_DELTA_T",
           "NEGLIGIBLE_COUPLINGS"]

#: The fault parameters of DESIGN.md Sec. 7.
FAULT_PARAMETERS: tuple[str, ...] = ("Rleak", "Irad_out", "Rrad", "Rleak_rad", "Rthermo", "Hpump",
                                     "Rhose_up", "Rhose_lo", "Rblock", "Rleak_up", "Grad",
                                     "Ipump", "Crad")

#: Fault parameters of the components the paper lists as able to fail (hoses,
#: radiator, thermostat, pump; Manders et al. 2000, Sec. III): the default of
#: :func:`cooling_model`.  Without the two DESIGN.md additions whose pressure
#: signatures equal Rleak-'s (Crad, Rleak_up).
PAPER_FAULTS: tuple[str, ...] = tuple(p for p in FAULT_PARAMETERS if p not in ("Crad", "Rleak_up"))

#: Sample time of the testbed's data acquisition (s).
SAMPLE_TIME = 0.02


def _time_constants() -> dict[str, float]:
    """Time constants (s) of the storage elements at the nominal operating point
    (values of cooling_model.md Sec. 3.8/3.9)."""
    q = 0.53e-3  # m^3/s
    k_e = 1e9 + 5e9 + 4e9 / 0.255**2 + 1e9  # hose_lo, block, thermostat, hose_up (Pa/(m^3/s)^2)
    r_e = 2 * k_e * q + 1.5e7  # incremental, plus the pump curve slope
    r_rad = 2 * 1e10 * q
    rho_c = 1040 * 3500
    return {
        "Ipump": 1.1e6 / r_e,
        "Chose_lo": 2e-10 * r_e,
        "Irad_out": 1.0e6 / r_rad,
        "Cth": 0.3e-3 / q,  # housing volume / flow
        "Cb": 7.0e-3 * rho_c / (1500 + rho_c * q),
        "Cr": 7.7e-3 * rho_c / (110 + rho_c * q),
        "Cm": 70e3 / (1500 + 15),
        "Cwax": 20.0,
        "Crad": float("inf"),  # no resistive path to atmosphere with the leaks closed
    }


#: Storage-element time constants (s) at the nominal operating point.
TIME_CONSTANTS: dict[str, float] = _time_constants()

#: Nominal temperature difference (K) that sets the gain rho*cp*dT of each
#: flow -> advection coupling (the nonlinear edges Q -> q_adv of the thermal
#: pseudo bond graph).  Steady state of the testbed plant at the nominal
#: operating point (cooling_model.md 3.8/3.9): T_b = 89.06, T_th = 88.90,
#: T_r = 85.45 degC.
COUPLING_DELTA_T: dict[tuple[str, str], float] = {
    ("Q_e", "q_adv_b"): 85.45 - 89.06,    # T_r - T_b
    ("Q_e", "q_adv_th"): 89.06 - 88.90,   # T_b - T_th
    ("Q_uh", "q_adv_r"): 88.90 - 85.45,   # T_th - T_r
}

#: Bound (K) on |dT| below which a flow -> advection coupling is negligible.
#: Through such an edge a flow change dQ moves the downstream temperature by at
#: most |dT| * |dQ|/Q, i.e. < 0.5 K even if the flow stops, while the order-2
#: path through the upstream temperature (dT ~ 3.5 K) moves it by several K;
#: the order-1 sign is then not what the sensor sees (diagnosis.md a.2,
#: "Nonlinear edges": a sign that cannot be fixed reliably is unknown).
NEGLIGIBLE_DELTA_T: float = 0.5

#: Couplings dropped by default (``negligible='auto'``): only Q_e -> q_adv_th
#: (|T_b - T_th| = 0.17 K; the other two have 3.4-3.6 K).
NEGLIGIBLE_COUPLINGS: tuple[tuple[str, str], ...] = tuple(
    k for k, dt in COUPLING_DELTA_T.items() if abs(dt) < NEGLIGIBLE_DELTA_T)


def cooling_bond_graph(lag: bool = False, expansion: str | bool | Iterable[str] = True,
                       faults: Iterable[str] | None = None,
                       negligible: Iterable[tuple[str, str]] = ()) -> BondGraph:
    """The cooling system's bond graph (hydraulic + thermal pseudo bond graph + couplings).

    Parameters
    ----------
    lag : bool
        Add the thermocouples' first-order lag (tau 3 s, cooling_model.md 3.6) as
        storage elements ``T1m``/``T2m`` fed by the coolant temperatures, and
        measure those instead of the coolant temperatures.
    expansion : 'mean', bool or iterable of str
        Thermal-expansion couplings into the air-pocket pressure: ``'mean'`` =
        from the aggregate ``T_bar`` (the summed coolant storages Cb + Cth + Cr,
        advection internal; see :func:`cooling_model`), True = from every
        coolant temperature (``T_b``, ``T_th``, ``T_r``), or a subset.
    faults : iterable of str, optional
        Parameters that are fault candidates (default :data:`FAULT_PARAMETERS`);
        the others stay in the graph without a fault label.
    negligible : iterable of (variable, element)
        Modulation edges left out (negligible nonlinear couplings, e.g.
        :data:`NEGLIGIBLE_COUPLINGS`).

    >>> bg = cooling_bond_graph()
    >>> sorted(bg.sensors)
    ['P1', 'P2', 'T1', 'T2']
    """
    keep = set(FAULT_PARAMETERS if faults is None else faults)
    unknown = keep - set(FAULT_PARAMETERS)
    if unknown:
        raise ValueError(f"faults: unknown parameter(s) {sorted(unknown)}; known: "
                         f"{', '.join(FAULT_PARAMETERS)}")
    bg = BondGraph()
    J = bg.add_junction

    def E(kind: str, name: str, param: str | None = None, conductance: bool = False) -> None:
        bg.add_element(kind, name, param if param in keep else None, conductance)

    # hydraulic part
    J("1", "1_E", "Q_e")
    E("Se", "Hpump", "Hpump")
    for r in ("Rpump", "Rhose_lo", "Rblock", "Rthermo"):
        E("R", r, None if r == "Rpump" else r)
    E("I", "Ipump", "Ipump")
    J("0", "0_P1", "P1")
    E("Sf", "Leak_up", "Rleak_up")  # leak flow into 0_P1 (negative = outflow); Rleak_up+ raises it
    J("1", "1_UH", "Q_uh")
    E("R", "Rhose_up", "Rhose_up")
    J("0", "0_TOP", "P_top")
    E("C", "Crad", "Crad")
    E("R", "Rleak_rad", "Rleak_rad")
    J("1", "1_RO", "Q_ro")
    E("I", "Irad_out", "Irad_out")
    E("R", "Rrad", "Rrad")
    J("0", "0_LH", "P2")
    E("C", "Chose_lo", None)
    E("R", "Rleak", "Rleak")
    B = bg.add_bond
    B("Hpump", "1_E")
    for x in ("Rpump", "Rhose_lo", "Rblock", "Rthermo", "Ipump"):
        B("1_E", x)
    B("0_LH", "1_E")
    B("1_E", "0_P1")
    B("Leak_up", "0_P1")
    B("0_P1", "1_UH")
    B("1_UH", "Rhose_up")
    B("1_UH", "0_TOP")
    B("0_TOP", "Crad")
    B("0_TOP", "Rleak_rad")
    B("0_TOP", "1_RO")
    B("1_RO", "Irad_out")
    B("1_RO", "Rrad")
    B("1_RO", "0_LH")
    B("0_LH", "Chose_lo")
    B("0_LH", "Rleak")
    # thermal pseudo bond graph
    J("0", "0_M", "T_m")
    E("C", "Cm")
    E("Sf", "Qin")
    E("R", "Gme", conductance=True)
    J("1", "1_J", "q_j")
    E("R", "Gj", conductance=True)
    J("0", "0_B", "T_b")
    E("C", "Cb")
    E("Sf", "q_adv_b")
    J("0", "0_TH", "T_th")
    E("C", "Cth")
    E("Sf", "q_adv_th")
    E("R", "Gth", conductance=True)
    J("0", "0_R", "T_r")
    E("C", "Cr")
    E("Sf", "q_adv_r")
    E("R", "Grad", "Grad", conductance=True)
    J("0", "0_W", "T_wax")
    E("C", "Cwax")
    E("Sf", "q_wax")
    B("Qin", "0_M")
    B("0_M", "Cm")
    B("0_M", "Gme")
    B("0_M", "1_J")
    B("1_J", "Gj")
    B("1_J", "0_B")
    B("0_B", "Cb")
    B("q_adv_b", "0_B")
    B("q_adv_th", "0_TH")
    B("0_TH", "Cth")
    B("0_TH", "Gth")
    B("q_adv_r", "0_R")
    B("0_R", "Cr")
    B("0_R", "Grad")
    B("q_wax", "0_W")
    B("0_W", "Cwax")
    # couplings (signal edges); advection q = rho cp Q (T_upstream - T)
    drop = set()
    for pair in negligible:
        if not (isinstance(pair, tuple) and len(pair) == 2):
            raise ValueError(f"negligible: expected (variable, element) pairs, got {pair!r}")
        drop.add(pair)
    dropped: set[tuple[str, str]] = set()

    def M(var: str, el: str, gain: int) -> None:
        if (var, el) in drop:
            dropped.add((var, el))
        else:
            bg.add_modulation(var, el, gain)
    M("Q_e", "q_adv_b", -1)      # T_r < T_b nominally
    M("T_r", "q_adv_b", +1)
    M("T_b", "q_adv_b", -1)
    M("Q_e", "q_adv_th", +1)     # T_b > T_th
    M("T_b", "q_adv_th", +1)
    M("T_th", "q_adv_th", -1)
    M("Q_uh", "q_adv_r", +1)     # T_th > T_r
    M("T_th", "q_adv_r", +1)
    M("T_r", "q_adv_r", -1)
    M("T_b", "q_wax", +1)        # wax pellet sits in the block outflow
    M("T_wax", "q_wax", -1)
    M("T_wax", "Rthermo", -1)    # hotter wax opens the valve
    temps = ("T_b", "T_th", "T_r")
    if isinstance(expansion, str) and expansion == "mean":
        # total coolant heat H = rho*cp*(V_b T_b + V_th T_th + V_r T_r) (Cb + Cth + Cr summed);
        # the advection terms telescope: rho*cp*[Q_e (T_r - T_b) + Q_e (T_b - T_th)
        # + Q_uh (T_th - T_r)] = 0 for Q_uh = Q_e, so only the boundary flows q_j, q_thl,
        # q_rej change T_bar = H / (rho*cp*V) (cooling_model.md 3.3, 3.5)
        bg.add_aggregate("T_bar", ("Cb", "Cth", "Cr"),
                         internal=("q_adv_b", "q_adv_th", "q_adv_r"))
        M("T_bar", "Crad", +1)   # V_air = ... - beta V (T_bar - T_fill): +2.1 kPa/K
        expansion = ()
    elif isinstance(expansion, str):
        raise ValueError(f"expansion: expected 'mean', a bool or a subset of {temps}, "
                         f"got {expansion!r}")
    elif expansion is True:
        expansion = temps
    elif expansion is False or expansion is None:
        expansion = ()
    else:
        expansion = tuple(expansion)
        if not set(expansion) <= set(temps):
            raise ValueError(f"expansion: expected a bool or a subset of {temps}, "
                             f"got {expansion!r}")
    if expansion:
        for t in expansion:
            M(t, "Crad", +1)     # thermal expansion compresses the air pocket
    bg.add_sensor("P1", "P1")
    bg.add_sensor("P2", "P2")
    if lag:
        for name, src in (("T1m", "T_th"), ("T2m", "T_b")):
            J("0", f"0_{name}", name)
            E("C", f"C_{name}")
            E("Sf", f"q_{name}")
            B(f"q_{name}", f"0_{name}")
            B(f"0_{name}", f"C_{name}")
            M(src, f"q_{name}", +1)
            M(name, f"q_{name}", -1)
        bg.add_sensor("T1", "T1m")
        bg.add_sensor("T2", "T2m")
    else:
        bg.add_sensor("T1", "T_th")
        bg.add_sensor("T2", "T_b")
    if drop - dropped:
        raise ValueError(f"negligible: no such coupling(s) {sorted(drop - dropped)}")
    return bg


def cooling_model(fast: str | Iterable[str] = "auto", lag: bool = True,
                  expansion: str | bool | Iterable[str] = "mean",
                  faults: str | Iterable[str] | None = None,
                  sample_time: float = SAMPLE_TIME,
                  negligible: str | Iterable[tuple[str, str]] = "auto",
                  negligible_as: str = "drop") -> TemporalCausalGraph:
    """The TCG of the cooling system's diagnosis model, measurements T1 T2 P1 P2.

    **Default fault set: the paper's components.**  Manders et al. (2000,
    Sec. III) name the components that can fail: the hoses, the radiator, the
    thermostat and the pump; :data:`PAPER_FAULTS` holds their parameters.  The
    paper's large-leak result (Sec. IV: exactly {Rleak-, Irad_out+} after
    step 2, temperatures still '0') is only possible with that model.  The
    extended set of DESIGN.md Sec. 7 (``faults='all'`` or
    ``faults=FAULT_PARAMETERS``) adds ``Crad`` (air pocket) and ``Rleak_up``
    (upper-hose leak); ``Crad+`` and ``Rleak_up-`` have pressure signatures
    identical to ``Rleak-`` (abrupt drop of P1 and P2, then a recovering
    slope), so the large leak then leaves 4 candidates.  They are separated
    only later by the slow T2 rise (outside the transient the paper refines
    on) or by an added ``P_top`` sensor (see :func:`transcend_lab.diagnosability`).

    **Faults of fast elements are outside the model.**  A storage element
    declared fast (``Ipump`` by default, time constant 12.6 ms < one 20 ms
    sample) is removed from the TCG together with its parameter, so a change
    of it (e.g. the testbed scenario ``'pump_inertia'``, Ipump x3) is never
    a candidate: its transient lies beyond the measurement bandwidth, and the
    paper's conclusion (Sec. V) is that such a parameter change should
    correspond to a structural change of the model, not a parametric fault.
    Use ``fast=()`` to diagnose it with the full-causality model.

    Parameters
    ----------
    fast : 'auto' or iterable of str
        Storage elements taken to zero.  ``'auto'``: those whose nominal time
        constant (:data:`TIME_CONSTANTS`) is below ``sample_time`` (Chose_lo
        and Ipump).  ``('Chose_lo',)`` is the hybrid TCG of cooling_model.md
        4.2, ``()`` the full-causality TCG.
    lag : bool
        Model the 3 s thermocouple lag (T1/T2 then measure lagged nodes
        ``T1m``/``T2m``, one integration further away).  On by default: the
        testbed's thermocouples have tau = 3 s (cooling_model.md 3.6), so
        what the sensors see is one integration behind the coolant; on the
        testbed (seeds 0-2) it keeps radiator_leak 3/3 (2/3 without) and
        changes no large/small-leak result.
    expansion : 'mean', bool or iterable of str
        Thermal expansion of the coolant into the air-pocket pressure
        (+2.1 kPa per K of mean coolant temperature, cooling_model.md 3.3).
        ``'mean'`` (default): through the heat-conserving mean temperature
        node ``T_bar`` (module docstring): advection does not enter it, only
        the heat crossing the coolant's boundary.  Without expansion
        ``fan_failure`` (Grad-) is never a candidate: its first alarm is the
        pressure rise of the expanding coolant (0/3 -> 3/3 seeds); Grad-
        predicts '+' on P1 and P2 at order 1.  ``True``: separate edges from
        ``T_b``, ``T_th`` and ``T_r`` (not heat-conserving: the opposite
        advection effects on the volumes give spurious '.', and Rhose_up-
        survives the large leak); a subset of those names keeps only those
        edges; ``False``: none.
    faults : 'paper', 'all' or iterable of str, optional
        Fault parameters.  None or ``'paper'`` (default): :data:`PAPER_FAULTS`;
        ``'all'``: :data:`FAULT_PARAMETERS` (DESIGN.md Sec. 7).  Parameters
        of fast elements are dropped in either case.
    sample_time : float
        Sample time (s) for ``fast='auto'``.
    negligible : 'auto' or iterable of (variable, element)
        Nonlinear couplings left out because their sign at the nominal point
        cannot be fixed reliably (diagnosis.md a.2).  ``'auto'``:
        :data:`NEGLIGIBLE_COUPLINGS`, the flow -> advection edges whose
        driving temperature difference (:data:`COUPLING_DELTA_T`) is below
        :data:`NEGLIGIBLE_DELTA_T` = 0.5 K, i.e. ``Q_e -> q_adv_th``
        (gain rho*cp*(T_b - T_th), T_b - T_th = 0.17 K, 4.6 % of the
        3.6 K of ``Q_e -> q_adv_b``).  Kept, it predicts an order-1 T1 fall
        for every flow decrease, but a 50 % flow drop moves T_th by only
        0.08 K that way while T_b (T2) warms by ~2 K and carries T1 with it
        (tau 0.57 s), so T1 is seen rising: the hose, block, pump and
        thermostat faults were refuted on the testbed (0/3 seeds kept for
        the hose/block faults, 3/3 without the edge).  ``()`` keeps every
        coupling.
    negligible_as : {'drop', 'unknown'}
        ``'drop'`` (default): leave the negligible couplings out;
        ``'unknown'``: keep them with an unknown sign
        (:meth:`~transcend_lab.model.tcg.TemporalCausalGraph.mark_unknown_sign`):
        their paths then give '.' (never refuting) instead of nothing.

    Returns
    -------
    TemporalCausalGraph

    Examples
    --------
    >>> sorted(cooling_model().params()) == sorted(set(PAPER_FAULTS) - {'Ipump'})
    True
    >>> sorted(set(cooling_model(faults='all').params()) - set(cooling_model().params()))
    ['Crad', 'Rleak_up']
    >>> 'Ipump' in cooling_model(fast=()).params()
    True
    """
    if faults is None:
        faults = PAPER_FAULTS
    elif isinstance(faults, str):
        if faults not in ("paper", "all"):
            raise ValueError(f"faults: expected 'paper', 'all' or an iterable of parameter "
                             f"names, got {faults!r}")
        faults = PAPER_FAULTS if faults == "paper" else FAULT_PARAMETERS
    if isinstance(fast, str):
        if fast != "auto":
            raise ValueError(f"fast: expected 'auto' or an iterable of element names, got {fast!r}")
        if not sample_time > 0:
            raise ValueError(
                f"sample_time: expected a positive number of seconds, got {sample_time!r}")
        fast = [k for k, tau in TIME_CONSTANTS.items() if tau < sample_time]
    if isinstance(negligible, str):
        if negligible != "auto":
            raise ValueError(f"negligible: expected 'auto' or an iterable of (variable, element) "
                             f"pairs, got {negligible!r}")
        negligible = NEGLIGIBLE_COUPLINGS
    negligible = tuple(negligible)
    if negligible_as not in ("drop", "unknown"):
        raise ValueError(f"negligible_as: expected 'drop' or 'unknown', got {negligible_as!r}")
    if negligible_as == "drop":
        return cooling_bond_graph(lag=lag, expansion=expansion, faults=faults,
                                  negligible=negligible).to_tcg(fast=fast)
    bg = cooling_bond_graph(lag=lag, expansion=expansion, faults=faults)
    known = {(var, el) for var, el, _ in bg.modulations}
    if set(negligible) - known:
        raise ValueError(f"negligible: no such coupling(s) {sorted(set(negligible) - known)}")
    tcg = bg.to_tcg(fast=fast)
    for var, el in negligible:
        head = next(w for u, w in tcg.graph.out_edges(var)
                    if w in (el, f"f_{el}", f"e_{el}"))
        tcg.mark_unknown_sign(var, head)
    return tcg
