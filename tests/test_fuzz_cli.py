"""Fuzzing the command line: many malformed variants of every input, never a traceback.

A seeded loop mutates a valid instance (JSON and CSV), plan, sweep config
and results file, one mutation or a few per case (a field replaced by a
value of another type, a huge or non-finite number, a key deleted, a deep
nesting, bytes flipped, the file cut short, a non-UTF-8 byte or a BOM
inserted, a digit from another script), and runs the command that reads it
in this process. Each case must end with exit 0, 1 or 2 and without an
exception escaping :func:`rsbench.cli.main` (which would be a traceback),
within :data:`CASE_SECONDS`. The default run is short; the long one is
behind ``slow``. A failure prints the seed and the mutations, which
reproduce it.
"""

from __future__ import annotations

import json
import random
import signal
from pathlib import Path

import pytest

from rsbench.cli import main
from tests.bench.fakes import write_inputs

#: wall seconds one case may take before it counts as a hang
CASE_SECONDS = 60
#: values a mutated field may take
VALUES = [None, True, False, 0, -1, 1.5, -0.0, 2**63, 10**30, 1e308, "", "x", " t1", "\u0664\u0663", [], {}, [1, [2]],
          {"a": {"b": 1}}, "9" * 200]
TEXT_LITERALS = ["9" * 5000, "NaN", "Infinity", "-Infinity", "1e999", "[" * 3000 + "]" * 3000, "\"\\ud800\""]


def _paths(obj, prefix=()):
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, prefix + (i,))


def _set(obj, path, value):
    node = obj
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _delete(obj, path):
    node = obj
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


def mutate_json(obj, rng: random.Random) -> tuple[bytes, list[str]]:
    """A malformed variant of ``obj`` as bytes, and what was done."""
    import copy

    obj = copy.deepcopy(obj)
    done = []
    marker = None
    for _ in range(rng.randint(1, 3)):
        paths = [p for p in _paths(obj) if p]
        if not paths:
            break
        path = rng.choice(paths)
        kind = rng.random()
        if kind < 0.6:
            value = copy.deepcopy(rng.choice(VALUES))  # never the shared list itself
            _set(obj, path, value)
            done.append(f"set {path} = {value!r}"[:120])
        elif kind < 0.75:
            _delete(obj, path)
            done.append(f"delete {path}")
        elif kind < 0.9 and marker is None:
            marker = rng.choice(TEXT_LITERALS)
            _set(obj, path, "@@MARK@@")
            done.append(f"literal {path} = {marker[:20]}")
        else:
            value = json.loads(json.dumps(obj))  # a copy of the document inside itself
            _set(obj, path, value if len(json.dumps(value)) < 20000 else [])
            done.append(f"nest the document at {path}")
    text = json.dumps(obj)
    if marker is not None:
        text = text.replace('"@@MARK@@"', marker)
    data = text.encode("utf-8", "surrogatepass")
    return mutate_bytes(data, rng, done, p=0.3)


def mutate_bytes(data: bytes, rng: random.Random, done: list[str], p: float = 1.0) -> tuple[bytes, list[str]]:
    if rng.random() >= p or not data:
        return data, done
    kind = rng.randrange(5)
    i = rng.randrange(len(data))
    if kind == 0:
        data = data[:i]
        done.append(f"cut at {i}")
    elif kind == 1:
        data = data[:i] + bytes([rng.randrange(256)]) + data[i + 1:]
        done.append(f"byte {i} replaced")
    elif kind == 2:
        data = data[:i] + b"\xff\xfe" + data[i:]
        done.append(f"non-UTF-8 at {i}")
    elif kind == 3:
        data = b"\xef\xbb\xbf" + data
        done.append("BOM")
    else:
        data = data.replace(b"1", "\u0661".encode(), 1)
        done.append("an Arabic-Indic digit")
    return data, done


def mutate_csv(text: str, rng: random.Random) -> tuple[bytes, list[str]]:
    lines = text.splitlines()
    done = []
    for _ in range(rng.randint(1, 3)):
        r = rng.randrange(len(lines))
        cells = lines[r].split(",")
        kind = rng.randrange(4)
        if kind == 0:
            c = rng.randrange(len(cells))
            cells[c] = rng.choice(["", " ", "9" * 40, "-5", "4_34", "+434", "\u0664\u0663\u0664", "1e3", "x", '"', "KOE"])
            done.append(f"cell {r},{c} = {cells[c]!r}")
        elif kind == 1:
            cells.pop(rng.randrange(len(cells)))
            done.append(f"drop a cell of line {r}")
        elif kind == 2:
            cells.append("extra")
            done.append(f"extra cell on line {r}")
        else:
            lines.insert(r, lines[r])
            done.append(f"repeat line {r}")
        lines[r] = ",".join(cells)
    return mutate_bytes(("\n".join(lines) + "\n").encode(), rng, done, p=0.3)


def mutate_toml(text: str, rng: random.Random) -> tuple[bytes, list[str]]:
    done = []
    swaps = [('methods = ["greedy"]', rng.choice(['methods = ["gready"]', 'methods = "greedy"', "methods = []",
                                                   'methods = ["greedy", 3]', 'methods = ["enumerate"]'])),
             ('seeds = [0, 1]', rng.choice(["seeds = {count = 100000000}", "seeds = [-1]", "seeds = [1.5]",
                                             "seeds = {start = 9223372036854775807, count = 2}", 'seeds = "x"'])),
             ('options = {threshold = 40}', rng.choice(["options = {bogus = 1}", "options = {threshold = -5}",
                                                        'options = "x"', "options = {timeout = inf}",
                                                        "options = {max_memory_gb = nan}", "options = {mode = 3}",
                                                        "options = {max_cycles = 99999999999999999999}"])),
             ('{file = "inst.json"}', rng.choice(['{file = "nope.json"}', '{file = 3}', '{trips = 1, stations = 14}',
                                                  '{preset = "paper-191"}', '{trips = 20, stations = 3, days = 0}',
                                                  "{}", '"inst.json"']))]
    for old, new in rng.sample(swaps, rng.randint(1, 2)):
        text = text.replace(old, new)
        done.append(f"{old} -> {new}")
    return mutate_bytes(text.encode(), rng, done, p=0.3)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    d = write_inputs(tmp_path_factory.mktemp("fuzz-base"))
    (d / "sweep.toml").write_text('[[runs]]\ninstances = [{file = "inst.json"}]\nmethods = ["greedy"]\n'
                                  'seeds = [0, 1]\noptions = {threshold = 40}\n')
    return d


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang()


def run_case(argv: list[str], what: list[str], seed: int, capsys) -> int:
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_SECONDS)
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    except _Hang:
        pytest.fail(f"seed {seed}: {argv[0]} ran longer than {CASE_SECONDS} s on: {what}")
    except BaseException as exc:  # noqa: BLE001 - this is what the test is looking for
        pytest.fail(f"seed {seed}: {argv[0]} raised {type(exc).__name__}: {exc} on: {what}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    _, err = capsys.readouterr()
    assert "Traceback" not in err, (seed, what, err)
    assert code in (0, 1, 2), (seed, what, code, err)
    return code


def fuzz(base: Path, tmp: Path, seed: int, capsys) -> str:
    """One case: a mutated input for one command; returns the command."""
    rng = random.Random(seed)
    target = rng.choice(["instance", "csv", "plan", "config", "results"])
    out = tmp / f"out-{seed}"
    if target == "instance":
        data, what = mutate_json(json.loads((base / "inst.json").read_text()), rng)
        path = tmp / f"i{seed}.json"
        path.write_bytes(data)
        argv = rng.choice([["validate", path, base / "plan.json"], ["convert", path, "--out", f"{out}.csv"],
                           ["cycles", path, "--max-cycles", "100000", "--mode", str(rng.choice([1, 2]))],
                           ["solve", path, "--method", "greedy", "--max-cycles", "100000", "--out", f"{out}.json"]])
    elif target == "csv":
        data, what = mutate_csv((base / "trips.csv").read_text(), rng)
        path = tmp / f"t{seed}.csv"
        path.write_bytes(data)
        flags = ["--stations", rng.choice(["HAM,BER", "HAM", "XYZ,BER", "", "HAM,BER,KOE"]),
                 "--days", rng.choice(["1", "0", "2", "99999999999999999999"])]
        argv = rng.choice([["convert", path, *flags, "--out", f"{out}.json"], ["validate", path, base / "plan.json", *flags]])
    elif target == "plan":
        data, what = mutate_json(json.loads((base / "plan.json").read_text()), rng)
        path = tmp / f"p{seed}.json"
        path.write_bytes(data)
        argv = ["validate", base / "inst.json", path, *(["--json"] if rng.random() < 0.5 else [])]
    elif target == "config":
        data, what = mutate_toml((base / "sweep.toml").read_text(), rng)
        path = base / f"s{seed}.toml"  # beside the instance, which it names relatively
        path.write_bytes(data)
        argv = ["sweep", path, "--out", f"{out}.jsonl", "--dry-run"]
    else:
        line = json.loads((base / "r.jsonl").read_text())
        data, what = mutate_json(line, rng)
        path = tmp / f"r{seed}.jsonl"
        path.write_bytes((base / "r.jsonl").read_bytes() + data.replace(b"\n", b" ") + b"\n")
        argv = rng.choice([["report", path, "--out", f"{out}-rep"],  # reads every line; renders (slow)
                           ["sweep", base / "sweep.toml", "--out", path, "--no-progress"]])  # resumes from it
    run_case(argv, what, seed, capsys)
    return argv[0]


def test_fuzz_short(base, tmp_path, capsys):
    """A short run on every kind of input (the default suite)."""
    pytest.importorskip("matplotlib")
    seen = {fuzz(base, tmp_path, seed, capsys) for seed in range(60)}
    assert seen == {"validate", "convert", "cycles", "solve", "sweep", "report"}


@pytest.mark.slow
def test_fuzz_long(base, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    for seed in range(1000, 4000):
        fuzz(base, tmp_path, seed, capsys)
