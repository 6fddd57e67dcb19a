"""Session-wide: hold the ports a careless cluster or dashboard would take by default.

Dask's scheduler (8786) and dashboard (8787) are held for the whole test session, as
another program on a user's machine might hold them, so a test that binds a fixed port
fails here instead of on someone else's machine. A port that something else already
holds is busy anyway and is left alone.
"""

import socket

import pytest

HELD_PORTS = (8786, 8787)


@pytest.fixture(scope="session", autouse=True)
def hold_default_dask_ports():
    held = []
    for port in HELD_PORTS:
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            s.bind(("0.0.0.0", port))
            s.listen(1)
            held.append(s)
        except OSError:
            s.close()
    yield [s.getsockname()[1] for s in held]
    for s in held:
        s.close()
