"""nlhinf.analysis.claims: every field a claims file may leave out reads as its default, every rule at its edge.

One row per field of :class:`Rule` and :class:`Claim`: the default a file that leaves it out gets (the
shipped ``[rule]`` writes these same numbers: margin 0.30, level 0.95, min_seeds 6, power target 0.8,
max_seeds 256; a claim's ``joint`` is ``"all"``, the largest peak over the joints, as the file's header
says), or the exact one-line refusal of a required field. A field without a row fails the coverage test.
"""

import dataclasses
import math

import pytest

from nlhinf.analysis.claims import Claim, Rule, read_claims
from nlhinf.errors import ClaimsError

TINY = math.nextafter(0.0, 1.0)
RATIO = (
    '[[claim]]\nclaim = "c"\nsection = "6"\nkind = "ratio"\nscenario = "two_link"\npaper = 0.35\n'
    'expect = "reproduced"\nreason = "r"\nnum = "nlpid"\nden = "nlpd"\n'
)
FAILS = (
    '[[claim]]\nclaim = "c"\nsection = "7"\nkind = "fails"\nscenario = "rm10"\npaper = 1.0\n'
    'expect = "reproduced"\nreason = "r"\ncontroller = "nlpd"\n'
)
WHERE = "claims file c.toml, claim 1"
# (field, file, text removed from it, the claim's or the rule's value, or the refusal)
ROWS = [
    ("Rule.margin", RATIO, "", ("rule", "margin"), 0.30),
    ("Rule.level", RATIO, "", ("rule", "level"), 0.95),
    ("Rule.min_seeds", RATIO, "", ("rule", "min_seeds"), 6),
    ("Rule.power_target", RATIO, "", ("rule", "power_target"), 0.8),
    ("Rule.max_seeds", RATIO, "", ("rule", "max_seeds"), 256),
    *[
        (f"Claim.{k}", RATIO, line, None, f"{WHERE} lacks the field '{k}'")
        for k, line in (
            ("claim", 'claim = "c"\n'),
            ("section", 'section = "6"\n'),
            ("scenario", 'scenario = "two_link"\n'),
            ("paper", "paper = 0.35\n"),
            ("expect", 'expect = "reproduced"\n'),
            ("reason", 'reason = "r"\n'),
        )
    ],  # fmt: skip
    (
        "Claim.kind",
        RATIO,
        'kind = "ratio"\n',
        None,
        f"{WHERE}: kind must be one of ratio, fails, all_joints_below_one, not None",
    ),  # fmt: skip
    ("Claim.num", RATIO, 'num = "nlpid"\n', None, f"{WHERE} lacks the field 'num'"),  # a ratio's: required
    ("Claim.den", FAILS, "", ("claim", "den"), ""),  # a fails claim's: none
    ("Claim.joint", RATIO, "", ("claim", "joint"), "all"),
    ("Claim.controller", RATIO, "", ("claim", "controller"), ""),
    ("Claim.margin", RATIO, "", ("claim", "margin"), None),  # the rule's margin
]


def _read(tmp_path, text):
    path = tmp_path / "c.toml"
    path.write_text(text)
    rule, claims = read_claims(path)
    return {"rule": rule, "claim": claims[0] if claims else None}


def test_every_field_of_the_rule_and_a_claim_has_its_row():
    fields = {f"{g.__name__}.{f.name}" for g in (Rule, Claim) for f in dataclasses.fields(g)}
    assert sorted(row[0] for row in ROWS) == sorted(fields)


@pytest.mark.parametrize(("field", "text", "removed", "where", "expected"), ROWS, ids=[r[0] for r in ROWS])
def test_a_claims_file_that_leaves_a_field_out_reads_its_default(tmp_path, field, text, removed, where, expected):
    if removed:
        assert text.count(removed) == 1
        text = text.replace(removed, "")
    if where is None:
        with pytest.raises(ClaimsError) as info:
            _read(tmp_path, text)
        assert str(info.value) == expected
        return
    got = getattr(_read(tmp_path, text)[where[0]], where[1])
    assert type(got) is type(expected) and got == expected, (field, got)


def test_a_file_without_a_rule_table_is_the_shipped_rule_and_one_that_writes_it_reads_the_same(tmp_path):
    """The shipped file writes the defaults out: a file that leaves ``[rule]`` out judges by the same rule."""
    shipped, _ = read_claims()
    assert _read(tmp_path, RATIO)["rule"] == shipped == Rule(0.30, 0.95, 6, 0.8, 256)
    assert _read(tmp_path, "")["claim"] is None  # an empty file: the default rule and no claim


ALL = RATIO.replace('kind = "ratio"', 'kind = "all_joints_below_one"').replace("paper = 0.35", "paper = 1.0")


@pytest.mark.parametrize(
    ("text", "old", "new", "message"),
    [
        # a ratio figure > 0: 0 refused, the least positive float taken
        (
            RATIO,
            "paper = 0.35",
            "paper = 0.0",
            f"{WHERE}: paper must be a positive ratio (its band lies about it), not 0",
        ),  # fmt: skip
        (RATIO, "paper = 0.35", f"paper = {TINY!r}", None),
        # an every-joint figure is 1 exactly: one float either side refused, written out (not "not 1")
        (ALL, "", "", None),
        (
            ALL,
            "paper = 1.0",
            f"paper = {math.nextafter(1.0, 2.0)!r}",
            f"{WHERE}: paper must be 1 (the ratio every joint's interval lies below), not 1.0000000000000002",
        ),  # fmt: skip
        (
            ALL,
            "paper = 1.0",
            f"paper = {math.nextafter(1.0, 0.0)!r}",
            f"{WHERE}: paper must be 1 (the ratio every joint's interval lies below), not 0.9999999999999999",
        ),  # fmt: skip
        # a claim's own margin > 0, and the rule's
        (RATIO, "den", f"margin = {TINY!r}\nden", None),
        (RATIO, "den", "margin = 0.0\nden", f"{WHERE}: margin must be positive, not 0"),
        ("[rule]\nmargin = 0.0\n" + RATIO, "", "", "claims file c.toml, [rule]: margin must be positive, not 0"),
        (f"[rule]\nmargin = {TINY!r}\n" + RATIO, "", "", None),
    ],
)
def test_a_claims_figures_and_margins_at_their_edges(tmp_path, text, old, new, message):
    """Each figure's and margin's rule exactly at its edge and one float beyond, each refusal its exact line."""
    text = text.replace(old, new, 1) if old else text
    if message is None:
        claim = _read(tmp_path, text)["claim"]
        assert claim.paper == float(text.split("paper = ")[1].split("\n")[0])
        return
    with pytest.raises(ClaimsError) as info:
        _read(tmp_path, text)
    assert str(info.value) == message
