"""``make demo``: the main job on the built-in default instance (grown by later issues)."""

from __future__ import annotations

import sys


def main() -> int:
    print("rsbench demo: not assembled yet")
    return 0


if __name__ == "__main__":
    sys.exit(main())
