"""Built-in networks: the paper's 5 hubs and 13 German long-distance hubs.

The data file ``data/hub_matrix.csv`` is derived from the project's
``shared/data/hub_matrix_13.csv`` (ERA RINF rail distances and DB 2019 GTFS
travel times, CC BY 4.0, "DB Fahrplan API, DB Vertrieb GmbH"): ``km`` is the
median rail km of observed ICE legs (2019) where there are any, else the
RINF fastest-path km; ``minutes`` is the median observed ICE time (2019)
where there is one, else the time estimated from km. It ships inside the
package, so nothing reads ``../shared`` at run time.
"""

from __future__ import annotations

import csv
from functools import lru_cache
from importlib import resources

import numpy as np

from .model import Network

__all__ = ["HUBS_13", "HUBS_5", "HUB_NAMES", "hub_network", "pair_legs_per_weekday"]

#: Station codes of the 13 hubs, in the order of the shared matrix.
HUBS_13 = ("KOE", "MUC", "BER", "FRA", "HAM", "STG", "HAN", "LPZ", "DRS", "NUE", "DUS", "MAN", "BRE")
#: The paper's 5 hubs: Cologne, Munich, Berlin, Frankfurt, Hamburg.
HUBS_5 = HUBS_13[:5]
HUB_NAMES = {
    "KOE": "Koeln Hbf",
    "MUC": "Muenchen Hbf",
    "BER": "Berlin Hbf",
    "FRA": "Frankfurt(Main)Hbf",
    "HAM": "Hamburg Hbf",
    "STG": "Stuttgart Hbf",
    "HAN": "Hannover Hbf",
    "LPZ": "Leipzig Hbf",
    "DRS": "Dresden Hbf",
    "NUE": "Nuernberg Hbf",
    "DUS": "Duesseldorf Hbf",
    "MAN": "Mannheim Hbf",
    "BRE": "Bremen Hbf",
}


@lru_cache(maxsize=None)
def _matrix() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    idx = {c: i for i, c in enumerate(HUBS_13)}
    k = len(HUBS_13)
    km = np.zeros((k, k), dtype=np.int64)
    mins = np.zeros((k, k), dtype=np.int64)
    legs = np.zeros((k, k), dtype=np.int64)
    text = resources.files(__package__).joinpath("data/hub_matrix.csv").read_text()
    for row in csv.DictReader(text.splitlines()):
        a, b = idx[row["a"]], idx[row["b"]]
        km[a, b] = km[b, a] = int(row["km"])
        mins[a, b] = mins[b, a] = int(row["minutes"])
        legs[a, b] = legs[b, a] = int(row["legs_per_weekday_2019"])
    return km, mins, legs


def hub_network(n_or_codes: int | tuple[str, ...] = 5) -> Network:
    """The built-in network of the first ``n`` hubs (1..13) or of given codes.

    Examples
    --------
    >>> net = hub_network(5)
    >>> net.codes
    ('KOE', 'MUC', 'BER', 'FRA', 'HAM')
    >>> int(net.km[net.index("KOE"), net.index("FRA")])
    178
    """
    if isinstance(n_or_codes, int):
        if not 1 <= n_or_codes <= len(HUBS_13):
            raise ValueError(f"stations: expected 1..{len(HUBS_13)}, got {n_or_codes}")
        codes = HUBS_13[:n_or_codes]
    else:
        codes = tuple(n_or_codes)
    km, mins, _ = _matrix()
    full = Network(HUBS_13, km, mins, tuple(HUB_NAMES[c] for c in HUBS_13))
    return full.subset(codes)


def pair_legs_per_weekday(codes: tuple[str, ...]) -> np.ndarray:
    """Observed legs per weekday (DB 2019, both directions) between each pair."""
    _, _, legs = _matrix()
    idx = [HUBS_13.index(c) for c in codes]
    return legs[np.ix_(idx, idx)].copy()
