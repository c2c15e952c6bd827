"""benchmarks/tools/: the mutation check's list still applies to the tree (a stale entry would count as survived)."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_mutation_applies_to_exactly_one_place():
    spec = importlib.util.spec_from_file_location("mutation", ROOT / "benchmarks" / "tools" / "mutation.py")
    mutation = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mutation)
    stale = [
        f"{i}: {what} ({rel})"
        for i, (what, rel, old, _, _) in enumerate(mutation.MUTATIONS, 1)
        if (ROOT / rel).read_text().count(old) != 1
    ]
    assert not stale, "\n".join(stale)
    # a dropped entry is a decision, not an accident (issue 31 added 38, 4, 6, 7, 4, 6, then 21; issue 33 4)
    assert len(mutation.MUTATIONS) == 139
    # the package is mutated, never the test oracle (tests/reference) the core is checked against
    assert all(rel.startswith("nlhinf/") for _, rel, _, _, _ in mutation.MUTATIONS)


def test_every_mutations_tests_name_a_test_file_and_function_that_exist():
    """A node id that names no test makes pytest exit 4 or 5, which the check no longer reads as a catch; this
    keeps the list from going stale that way: each ``FILE::FUNCTION[...]`` names a file and a function in it."""
    spec = importlib.util.spec_from_file_location("mutation", ROOT / "benchmarks" / "tools" / "mutation.py")
    mutation = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mutation)
    stale = []
    for i, (_, _, _, _, tests) in enumerate(mutation.MUTATIONS, 1):
        for test in (t for t in tests if not t.startswith("-")):
            file, _, node = test.partition("::")
            path = ROOT / file
            function = node.split("[", 1)[0].split("::")[-1]
            if not path.is_file() or (function and f"def {function}(" not in path.read_text()):
                stale.append(f"{i}: {test}")
    assert not stale, "\n".join(stale)
