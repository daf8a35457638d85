"""python/tests/records.py — what the Python tests share: compare(a, b), two run records equal
key for key, every value exactly but cost.wall_seconds (pytest puts this directory on
sys.path, so the test files import it as `from records import compare`)."""


def compare(a, b, path=""):
    """Every key equal, recursively, and every value but cost.wall_seconds exactly."""
    assert type(a) == type(b), f"{path}: {type(a).__name__} != {type(b).__name__}"
    if isinstance(a, dict):
        assert sorted(a) == sorted(b), f"{path}: keys {sorted(a)} != {sorted(b)}"
        for k in a:
            compare(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            compare(x, y, f"{path}[{i}]")
    elif path != ".cost.wall_seconds":
        assert a == b, f"{path}: {a!r} != {b!r}"
