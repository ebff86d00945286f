"""Seeded timetable generator: the paper-sized preset and growing sizes.

The generator draws a timetable on the built-in hub network
(:func:`rsbench.instances.networks.hub_network`) whose pair frequencies follow
the real 2019 DB long-distance timetable.

Construction (all random choices from ``numpy.random.default_rng(seed)``)
-------------------------------------------------------------------------
1. **Pair weights.** For stations ``a < b`` the weight ``w_ab`` is the
   number of observed legs per weekday between them
   (:func:`~rsbench.instances.networks.pair_legs_per_weekday`). Pairs with
   no observed leg (only in ``generate_sized`` with ``K > 5``) get the
   *gravity fallback* ``w_ab = GRAVITY_DAMPING * alpha / km_ab``, where
   ``alpha`` is the median of ``legs * km`` over the observed pairs of the
   13-hub matrix: a pair with no direct ICE service is served, but at a
   fifth of what its distance alone would suggest.
2. **Round trips.** ``n // 2`` round trips (a trip ``a -> b`` and a trip
   ``b -> a``) are apportioned to the pairs in proportion to ``w`` by the
   largest-remainder (Hamilton) method, ties broken by pair order. Because
   every trip comes with its reverse, every station has as many departures
   as arrivals over the period, so circulations exist. An odd ``n`` adds
   one triangle ``a -> b -> c -> a`` on the three heaviest pairs' stations
   (not possible for ``K = 2``, where an odd ``n`` is refused).
3. **Days.** The round trips of each pair are spread over the days as
   evenly as possible (``c // days`` per day, the remainder on random days).
4. **Departures.** Each trip's departure is drawn independently inside the
   operating day ``[05:00, 22:00]`` of its day: with probability
   ``PEAK_SHARE`` from one of the peaks ``PEAKS`` (normal, standard deviation
   ``PEAK_SD`` minutes, clipped to the operating day), else uniformly.
   The departure is at most ``P - minutes`` so that the arrival is inside
   the period ``P = days * 1440``. This mix of uniform and clustered peak
   hours is the calibration knob (see below).
5. **Times and km.** ``minutes = round(minutes_ab * u)`` with
   ``u ~ U[1 - JITTER, 1 + JITTER]``; ``km = km_ab`` (the network value).
6. **Serviceability.** Trips that no mode-2 cycle can contain
   (:func:`rsbench.instances.checks.unserviceable_trips`) have their
   departure redrawn (same generator stream) until none is left.
7. Trips are sorted by (departure, origin, destination) and named
   ``t001, t002, ...`` (at least three digits) in that order.

Calibration of ``paper-190``
----------------------------
The knob is the share of departures drawn from the peaks. Mode-1 cycle
pool sizes (all cycles, README semantics) of seeds 0..4 (0..9 in
brackets) for some settings::

    PEAK_SHARE  PEAK_SD  mode-1 cycles, seeds 0..4
    0.0         -        585458 600061 282451 541990 773415  (uniform)
    0.5         75       256568 164753 553712 251919 274220
    0.7         75       640395 209226 262813 131599 208039
    0.9         45        22551  75223  36043  29871  33739
    0.9         75        74442 174130 118401  70594  95702  [94054 219563 116382 123793 70014]
    0.9         90       133095 232258 202358 171573 159147

Chosen: ``PEAK_SHARE = 0.9``, ``PEAK_SD = 75`` (peaks 07:30 and 17:00):
every seed 0..9 lands in 70,000..220,000, seed 4 at 95,702 beside the
paper's 98,557 on the real data (the brief asks for 30,000..300,000).
The counts are in :data:`PAPER_190_MODE1_COUNTS`. Uniform departures give
far more cycles (every arrival can meet many later departures); clustered
peaks make most trips of one peak unable to chain with each other.

Travel times of ``paper-190`` (seed 0): shortest trip and mean trip are in
``instance.meta["generator"]`` (``min_trip_hours``, ``mean_trip_hours``).

Density of ``generate_sized``
-----------------------------
The operating day, peaks and jitter are the same for every size; the trip
density is ``n_trips / (n_stations * days)`` trips per station and day and
grows linearly with ``n_trips`` (``paper-190``: 19 per station and day).
"""

from __future__ import annotations

import numpy as np

from .errors import InstanceError
from .model import MAX_DAYS, MINUTES_PER_DAY, Instance, Params, Timetable
from .networks import HUBS_13, hub_network, pair_legs_per_weekday

__all__ = [
    "PRESETS",
    "PAPER_190_MODE1_COUNTS",
    "generate",
    "generate_sized",
    "sized_params",
    "apportion",
    "MAX_TRIPS",
]

#: first departure of an operating day (05:00) and the last (22:00), minutes
DAY_START = 5 * 60
DAY_END = 22 * 60
#: peak hours (minutes from midnight) and spread
PEAKS = (7 * 60 + 30, 17 * 60)
PEAK_SD = 75
#: share of departures drawn from a peak instead of uniformly
PEAK_SHARE = 0.9
#: relative jitter of travel minutes
JITTER = 0.08
#: damping of the gravity fallback for pairs with no observed legs
GRAVITY_DAMPING = 0.2
#: redraws of unserviceable trips before giving up
MAX_REDRAWS = 50
#: the most trips of :func:`generate_sized` (the command line's ``--trips`` cap)
MAX_TRIPS = 10_000_000

#: presets: name -> keyword arguments of :func:`generate_sized` plus params
PRESETS: dict[str, dict] = {
    "paper-190": {"n_trips": 190, "n_stations": 5, "days": 2},
}

#: mode-1 cycle counts of ``generate("paper-190", seed)`` for seeds 0..4
#: (counted by the calibration; checked against the enumerator in the tests)
PAPER_190_MODE1_COUNTS: dict[int, int] = {0: 74442, 1: 174130, 2: 118401, 3: 70594, 4: 95702}


def apportion(total: int, weights) -> np.ndarray:
    """Split ``total`` into whole parts proportional to ``weights``.

    Largest remainder (Hamilton) method: every part gets
    ``floor(total * w_i / sum(w))``, and the units left go to the largest
    remainders, ties to the lower index.

    Examples
    --------
    >>> apportion(10, [1, 1, 1]).tolist()
    [4, 3, 3]
    >>> apportion(5, [0, 2, 3]).tolist()
    [0, 2, 3]
    """
    w = np.asarray(weights, dtype=float)
    if total < 0 or w.ndim != 1 or w.size == 0 or np.any(w < 0) or w.sum() <= 0:
        raise InstanceError(f"apportion: expected total >= 0 and non-negative weights with a positive sum")
    quota = total * w / w.sum()
    parts = np.floor(quota + 1e-9).astype(np.int64)
    left = total - int(parts.sum())
    rem = quota - parts
    order = sorted(range(w.size), key=lambda i: (-round(rem[i], 12), i))
    for i in order[:left]:
        parts[i] += 1
    return parts


def _gravity_alpha() -> float:
    net = hub_network(13)
    legs = pair_legs_per_weekday(net.codes)
    iu = np.triu_indices(len(net.codes), 1)
    obs = legs[iu] > 0
    return float(np.median(legs[iu][obs] * net.km[iu][obs]))


def pair_weights(codes: tuple[str, ...]) -> tuple[list[tuple[int, int]], np.ndarray, np.ndarray]:
    """Pairs ``(a, b)``, ``a < b``, their weights and whether each is observed.

    Observed legs per weekday where there are any, else the gravity fallback
    ``GRAVITY_DAMPING * alpha / km`` (module docstring, step 1).
    """
    net = hub_network(codes)
    legs = pair_legs_per_weekday(codes)
    alpha = _gravity_alpha()
    pairs, w, obs = [], [], []
    k = len(codes)
    for a in range(k):
        for b in range(a + 1, k):
            pairs.append((a, b))
            if legs[a, b] > 0:
                w.append(float(legs[a, b]))
                obs.append(True)
            else:
                w.append(GRAVITY_DAMPING * alpha / float(net.km[a, b]))
                obs.append(False)
    return pairs, np.array(w), np.array(obs)


def _draw_departure(rng, day: int, minutes: int, period: int) -> int:
    lo = day * MINUTES_PER_DAY + DAY_START
    hi = min(day * MINUTES_PER_DAY + DAY_END, period - minutes)
    if hi < lo:
        raise InstanceError(
            f"generator: a {minutes}-minute trip cannot depart inside the operating day {day + 1}"
        )
    if rng.random() < PEAK_SHARE:
        peak = PEAKS[int(rng.integers(len(PEAKS)))]
        t = day * MINUTES_PER_DAY + peak + rng.normal(0.0, PEAK_SD)
        return int(min(max(round(t), lo), hi))
    return int(rng.integers(lo, hi + 1))


def _maintenance_station(codes: tuple[str, ...]) -> str:
    return "HAM" if "HAM" in codes else codes[0]


def sized_params(n_stations: int) -> Params:
    """The default parameters of :func:`generate_sized` on ``n_stations`` hubs (paper's, HAM or KOE).

    Examples
    --------
    >>> sized_params(3).maintenance_station, sized_params(5).maintenance_station
    ('KOE', 'HAM')
    """
    return Params(maintenance_station=_maintenance_station(HUBS_13[:n_stations]))


def generate_sized(
    n_trips: int, n_stations: int, seed: int = 0, days: int = 2, *, name: str | None = None, params: Params | None = None
) -> Instance:
    """A timetable of ``n_trips`` trips on the first ``n_stations`` hubs.

    Parameters
    ----------
    n_trips : int
        Number of trips, ``2 .. MAX_TRIPS`` (odd numbers need ``n_stations >= 3``).
    n_stations : int
        ``2 .. 13``: the first ``n_stations`` of
        :data:`~rsbench.instances.networks.HUBS_13`. Maintenance is at
        Hamburg (``HAM``) when it is among them (``n_stations >= 5``), else
        at the first hub, Cologne (``KOE``).
    seed : int
        Seed of every random choice; same arguments, same instance.
    days : int
        Planning period in days, ``1 ..`` :data:`~rsbench.instances.model.MAX_DAYS`
        (3660, ten years); the round trips of each pair are
        spread evenly over them (construction step 3).
    name : str, optional
        Instance name (default ``sized-<N>x<K>-s<seed>``).
    params : Params, optional
        Planning parameters, for example the maintenance rule
        ``"interval"`` and several maintenance stations for a multi-day
        period; their stations must be among the hubs. Trips that no cycle
        can contain under them are redrawn (step 6). Default: the paper's,
        with the maintenance station above.

    Returns
    -------
    Instance
        With ``params`` (default paper-default
        :class:`~rsbench.instances.model.Params` except the maintenance
        station) and provenance in ``meta["generator"]``.

    Examples
    --------
    >>> inst = generate_sized(20, 3, seed=1)
    >>> inst.timetable.n_trips, inst.network.codes, inst.params.maintenance_station
    (20, ('KOE', 'MUC', 'BER'), 'KOE')
    >>> generate_sized(11, 2)
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: trips: an odd number of trips (11) cannot be direction-balanced on 2 stations; expected an even number
    """
    for nm, v, lo, hi in (("trips", n_trips, 2, MAX_TRIPS), ("stations", n_stations, 2, None),
                          ("days", days, 1, MAX_DAYS), ("seed", seed, 0, None)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v < lo:
            raise InstanceError(f"{nm}: expected a whole number >= {lo}, got {v!r}")
        if hi is not None and v > hi:
            raise InstanceError(f"{nm}: expected a whole number in {lo}..{hi}, got {v}")
    # plain ints from here on (numpy integers would reach the instance and its JSON)
    n_trips, n_stations, days, seed = int(n_trips), int(n_stations), int(days), int(seed)
    if n_stations > len(HUBS_13):
        raise InstanceError(f"stations: expected 2..{len(HUBS_13)}, got {n_stations}")
    if n_trips % 2 and n_stations < 3:
        raise InstanceError(
            f"trips: an odd number of trips ({n_trips}) cannot be direction-balanced on 2 stations; expected an even number"
        )
    codes = HUBS_13[:n_stations]
    net = hub_network(codes)
    period = days * MINUTES_PER_DAY
    rng = np.random.default_rng(int(seed))
    pairs, w, obs = pair_weights(codes)
    n_round = n_trips // 2 - (1 if n_trips % 2 else 0)
    counts = apportion(n_round, w)

    # legs as [origin, destination, day]
    legs: list[list[int]] = []
    for (a, b), c in zip(pairs, counts):
        per_day = np.full(days, c // days)
        extra = c % days
        if extra:
            per_day[rng.choice(days, size=extra, replace=False)] += 1
        for day, cd in enumerate(per_day):
            for _ in range(int(cd)):
                legs.append([a, b, day])
                legs.append([b, a, day])
    if n_trips % 2:
        top = [pairs[i] for i in np.argsort(-w, kind="stable")]
        a, b = top[0]
        c = next(x for p in top[1:] for x in p if x not in (a, b))
        day = int(rng.integers(days))
        legs += [[a, b, day], [b, c, day], [c, a, day]]

    n = len(legs)
    orig = np.array([x[0] for x in legs], dtype=np.int64)
    dest = np.array([x[1] for x in legs], dtype=np.int64)
    day_of = [x[2] for x in legs]
    mins = np.empty(n, dtype=np.int64)
    dep = np.empty(n, dtype=np.int64)
    for i in range(n):
        base = int(net.minutes[orig[i], dest[i]])
        mins[i] = max(1, int(round(base * rng.uniform(1 - JITTER, 1 + JITTER))))
        dep[i] = _draw_departure(rng, day_of[i], int(mins[i]), period)
    km = net.km[orig, dest].astype(np.int64)
    if params is None:
        params = sized_params(n_stations)
    elif not isinstance(params, Params):
        raise InstanceError(f"params: expected a Params, got {type(params).__name__}")
    for code in params.maintenance_stations:
        if code not in codes:
            raise InstanceError(f"params.maintenance_stations: {code!r} is not among the hubs {', '.join(codes)}")

    from .checks import unserviceable_trips  # late import: checks imports nothing from here

    def build(dep_arr) -> Instance:
        order = sorted(range(n), key=lambda i: (int(dep_arr[i]), int(orig[i]), int(dest[i]), i))
        width = max(3, len(str(n)))
        tt = Timetable(
            net,
            tuple(f"t{j + 1:0{width}d}" for j in range(n)),
            orig[order],
            dest[order],
            dep_arr[order],
            dep_arr[order] + mins[order],
            km[order],
            days,
        )
        return Instance(name or f"sized-{n_trips}x{n_stations}-s{seed}", tt, params), order

    inst, order = build(dep)
    redraws = 0
    while True:
        bad = unserviceable_trips(inst)
        if not bad:
            break
        redraws += 1
        if redraws > MAX_REDRAWS:
            raise InstanceError(
                f"generator: trips {', '.join(bad)} stay unserviceable after {MAX_REDRAWS} redraws "
                f"(period {days} day(s) too short for this network?)"
            )
        pos = {inst.timetable.ids[j]: order[j] for j in range(n)}
        for tid in bad:
            i = pos[tid]
            dep[i] = _draw_departure(rng, day_of[i], int(mins[i]), period)
        inst, order = build(dep)

    tt = inst.timetable
    dur = tt.arrival - tt.departure
    meta = {
        "generator": {
            "function": "generate_sized",
            "n_trips": int(n_trips),
            "n_stations": int(n_stations),
            "days": int(days),
            "seed": int(seed),
            "peak_share": PEAK_SHARE,
            "peaks": list(PEAKS),
            "peak_sd": PEAK_SD,
            "jitter": JITTER,
            "redraws": redraws,
            "gravity_pairs": [f"{codes[a]}-{codes[b]}" for (a, b), o, c in zip(pairs, obs, counts) if not o and c],
            "min_trip_hours": round(float(dur.min()) / 60, 3),
            "mean_trip_hours": round(float(dur.mean()) / 60, 3),
            "trips_per_station_day": round(n / (n_stations * days), 3),
        }
    }
    return Instance(inst.name, tt, params, meta)


def generate(preset: str = "paper-190", seed: int = 0) -> Instance:
    """The instance of a named preset (see :data:`PRESETS`).

    ``paper-190``: the paper's 5 hubs (Cologne, Munich, Berlin, Frankfurt,
    Hamburg), 190 trips over 2 days, paper-default parameters (maintenance
    at Hamburg for 120 min, ``l_max`` 4000 km, turnaround 0, ``T`` 40).

    Examples
    --------
    >>> inst = generate("paper-190", seed=0)
    >>> inst.name, inst.timetable.n_trips, inst.timetable.days
    ('paper-190', 190, 2)
    >>> generate("paper-9")
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: preset: unknown preset 'paper-9'; expected one of paper-190
    """
    if preset not in PRESETS:
        raise InstanceError(f"preset: unknown preset {preset!r}; expected one of {', '.join(PRESETS)}")
    inst = generate_sized(**PRESETS[preset], seed=seed, name=preset)
    meta = dict(inst.meta)
    meta["generator"] = dict(meta["generator"], function="generate", preset=preset)
    return inst.replace(meta=meta)
