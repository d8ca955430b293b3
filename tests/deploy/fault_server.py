"""A real ppj service process whose generator fails on purpose, for test_faults.py.

    python fault_server.py PORT

It is the service's own app (ppj_service.app.create_app) on its own HTTP layer on 127.0.0.1:PORT, with
create_app's `generate` hook set to the core's generator wrapped so that:
- seed 666 fails on its first two generations, then works;
- seed 668 fails once after 0.5 s (while concurrent identical requests wait for it), then works;
- seed 669 always raises MemoryError;
- seed 670 always raises TypeError (a stand-in for a bug in the service: 500, not 503);
every other seed is generated normally by ppj.generate.
"""

from __future__ import annotations

import sys
import threading
import time

import numpy as np


def main() -> None:
    import ppj
    from ppj_service.app import create_app
    from ppj_service.server import run_app
    from ppj_service.settings import Settings

    failures_left = {666: 2, 668: 1}
    lock = threading.Lock()

    def generate(count: int, seed: int, offset: int, dtype: str, out: np.ndarray | None) -> np.ndarray:
        if seed == 669:
            raise MemoryError("injected: out of memory")
        if seed == 670:
            raise TypeError("injected bug")
        with lock:
            fail = failures_left.get(seed, 0) > 0
            if fail:
                failures_left[seed] -= 1
        if fail:
            if seed == 668:
                time.sleep(0.5)
            raise RuntimeError(f"injected fault for seed {seed}")
        return ppj.generate(count, seed, offset=offset, dtype=dtype, out=out)

    port = int(sys.argv[1])
    settings = Settings(host="127.0.0.1", port=port, cache_bytes=64 << 20, access_log=False)
    app = create_app(settings, generate=generate)
    run_app(app, settings)


if __name__ == "__main__":
    main()
