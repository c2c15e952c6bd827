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
    # a dropped entry is a decision, not an accident (issue 31 added 38, 4, 6, 7, 4, then 6; issue 33 4)
    assert len(mutation.MUTATIONS) == 118
    # the package is mutated, never the test oracle (tests/reference) the core is checked against
    assert all(rel.startswith("nlhinf/") for _, rel, _, _, _ in mutation.MUTATIONS)
