"""The generator's instances are frozen: byte-identical instance JSON for existing seeds and sizes.

The digests below were computed with the code on main before the serviceability
check became near-linear (issue 17): its ``checks.unserviceable_trips`` patched
in, ``save_instance`` written to a file, the first 16 hex digits of its
SHA-256. The committed paper-190 cycle counts and reports depend on these
instances. The "tight" cases redraw many departures (``meta["generator"]["redraws"]``),
so they exercise the serviceability check inside the generator; the
"tight-interval" ones give up after the redraws, and the error message (which
names the trips) is digested instead.
"""

import hashlib

import pytest

from rsbench.instances.errors import InstanceError
from rsbench.instances.generator import generate, generate_sized
from rsbench.instances.io import save_instance
from rsbench.instances.model import Params

FROZEN = {
    ("generate", "paper-190", 0): "cecc51c56449c17c",
    ("generate", "paper-190", 1): "8f80ac93496fe8aa",
    ("generate", "paper-190", 2): "00381612f56a2f42",
    ("generate", "paper-190", 3): "8aebb16eeb670300",
    ("generate", "paper-190", 4): "5190db83b1d827f6",
    ("generate", "paper-190", 5): "1bf48f5ebee2d5be",
    ("generate", "paper-190", 6): "6ddf57c203d1ad46",
    ("generate", "paper-190", 7): "f20f0e013ddcd207",
    ("generate", "paper-190", 8): "5890a0d2c240b88e",
    ("generate", "paper-190", 9): "eaa5d005b1384227",
    ("sized", 20, 3, 1, 1): "8a7cef47ca2c4947",
    ("sized", 190, 5, 0, 2): "4506083e7b47800c",
    ("sized", 501, 7, 2, 3): "f2bfe05e9cc707a1",
    ("sized", 1000, 13, 0, 2): "b588a40958ca9853",
    ("sized", 2000, 13, 1, 7): "334d51f3a61b3617",
    ("sized", 5000, 13, 3, 2): "02e2cb0ad6895562",
    ("sized", 400, 2, 5, 1): "356302a1fd911f25",
    ("interval", 600, 6, 4, 3): "d5e157286d137d51",
    ("tight", 300, 6, 0): "d98ff819b59b5ec4",
    ("tight", 1000, 13, 1): "91f55aa009d4c015",
    ("tight", 3000, 13, 0): "9b5dd64d015530c3",
    ("tight-interval", 1100): "fe818fed08b9762f",
    ("tight-interval", 1300): "8af0e358cac3c4f5",
    ("tight-interval", 1600): "f6816b16d2cc606e",
}

#: the cases of the default suite (a few seconds); the rest run with ``-m slow``
FAST = {("generate", "paper-190", s) for s in range(10)} | {
    ("sized", 20, 3, 1, 1), ("sized", 190, 5, 0, 2), ("sized", 501, 7, 2, 3), ("sized", 1000, 13, 0, 2),
    ("sized", 400, 2, 5, 1), ("tight", 300, 6, 0),
}
P2 = Params(maintenance_stations=("HAM", "MUC"), maintenance_minutes=400, l_max_km=2000)


def _digest(inst, tmp_path) -> str:
    path = tmp_path / "x.json"
    save_instance(inst, path)
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def _make(case, tmp_path) -> str:
    kind = case[0]
    if kind == "generate":
        return _digest(generate(case[1], seed=case[2]), tmp_path)
    if kind == "sized":
        n, k, s, days = case[1:]
        return _digest(generate_sized(n, k, seed=s, days=days), tmp_path)
    if kind == "interval":
        n, k, s, days = case[1:]
        params = Params(maintenance_stations=("HAM", "MUC"), maintenance_rule="interval", l_max_km=1500)
        return _digest(generate_sized(n, k, seed=s, days=days, params=params), tmp_path)
    if kind == "tight":
        n, k, s = case[1:]
        inst = generate_sized(n, k, seed=s, days=1, params=P2)
        assert inst.meta["generator"]["redraws"] > 0
        return _digest(inst, tmp_path)
    params = Params(maintenance_stations=("HAM", "BER"), maintenance_rule="interval", l_max_km=case[1])
    with pytest.raises(InstanceError, match="stay unserviceable") as err:
        generate_sized(600, 6, seed=1, days=2, params=params)
    return hashlib.sha256(str(err.value).encode()).hexdigest()[:16]


@pytest.mark.parametrize(
    "case", [c if c in FAST else pytest.param(c, marks=pytest.mark.slow) for c in FROZEN], ids=str
)
def test_generated_instances_are_byte_identical_to_mains(case, tmp_path):
    assert _make(case, tmp_path) == FROZEN[case]
