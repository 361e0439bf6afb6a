"""PartitionSet's vectorised paths against their element-by-element definitions, on beliefs of noisy dialogues."""

import copy
import json

import numpy as np
import pytest

from dm_core.belief import grounding
from dm_core.belief.partitions import PartitionSet, SlotSpace


def reference_partitions_dict(parts):
    """``PartitionSet.to_dict`` as it was written before issue 13 (one ``describe`` per leaf)."""
    node, parent = parts._compact_tree()
    leaves = []
    for i in range(len(parts)):
        goal, excluded = parts.describe(i)
        leaves.append({"goal": goal, "excluded": {s: sorted(v) for s, v in excluded.items()}, "node": int(node[i])})
    return {"leaves": leaves, "parent": parent.tolist()}


def reference_hypotheses(b):
    """``HISBelief.to_dict``'s hypotheses as they were written before issue 13 (element by element)."""
    return [{"partition": int(p), "mass": float(m), "last_user_act": str(u),
             "grounding": {s: grounding.STATES[int(x)] for s, x in zip(b.space.slots, h) if x}}
            for p, m, u, h in zip(b._part, b._mass, b._uact, b._hist)]


def reference_groups(parts, s):
    """Partitions that agree on every slot but s, by ``np.unique`` over rows (the definition)."""
    cols = parts.space.columns(s)
    others = np.concatenate([np.delete(parts.fixed, s, axis=1).astype(np.int64),
                             np.delete(parts.excl, np.arange(cols.start, cols.stop), axis=1)], axis=1)
    return np.unique(others, axis=0, return_inverse=True)[1].ravel()


def same_grouping(a, b):
    """Whether two labellings put the same items together (whatever the labels)."""
    first_a, first_b = {}, {}
    return ([first_a.setdefault(x, i) for i, x in enumerate(a.tolist())]
            == [first_b.setdefault(x, i) for i, x in enumerate(b.tolist())])


@pytest.mark.parametrize("name", ["towninfo", "camrest"])
def test_to_dict_equals_the_per_leaf_definition(name, request, noisy_dialogues):
    domain = request.getfixturevalue(name)
    sizes = set()
    for dlg in noisy_dialogues(domain):
        b = dlg.belief
        sizes.add(len(b.parts))
        d = b.to_dict()
        # repr tells 1 from 1.0 and True and a numpy scalar from a Python one: the values and their types agree
        assert repr(d["partitions"]) == repr(reference_partitions_dict(b.parts))
        assert repr(d["hypotheses"]) == repr(reference_hypotheses(b))
        assert json.dumps(dlg.to_dict()) == json.dumps(type(dlg).from_dict(dlg.to_dict(), domain, dlg.policy).to_dict())
    assert max(sizes) > 20  # the dialogues reach beliefs with many partitions


@pytest.mark.parametrize("name", ["towninfo", "camrest"])
def test_groups_without_groups_as_the_row_unique_does(name, request, noisy_dialogues):
    domain = request.getfixturevalue(name)
    checked = 0
    for dlg in noisy_dialogues(domain, n=3):
        parts = dlg.belief.parts
        for s in range(len(parts.space.slots)):
            assert same_grouping(parts.groups_without(s), reference_groups(parts, s))
            checked += 1
    assert checked > 50


@pytest.mark.parametrize("name", ["towninfo", "camrest"])
def test_a_repeated_split_it_skips_is_one_a_fresh_copy_would_not_make(name, request, noisy_dialogues):
    """``split`` returns at once for a value it split on since the last merge, drop or empty partition: on every
    belief of noisy dialogues, for every value of every slot, it makes a split exactly when a copy of the
    partitions that has not seen their history does."""
    domain = request.getfixturevalue(name)
    pairs = [(s, v) for s in domain.informable for v in list(domain.values(s)) + ["dontcare"]]
    unsplit = 0
    for dlg in noisy_dialogues(domain, n=4):
        parts = dlg.belief.parts
        keep = {id(parts.space): parts.space}
        for slot, value in pairs:
            seen = copy.deepcopy(parts, dict(keep))
            fresh = PartitionSet(parts.space, parts.fixed.copy(), parts.excl.copy(), parts.node.copy(),
                                 parts.parent.copy())
            made = seen.split(slot, value)
            assert [op[0].tolist() for op in made] == [op[0].tolist() for op in fresh.split(slot, value)]
            unsplit += not made
    assert unsplit > 50


def test_a_split_on_a_slot_of_one_entity_type_is_made_again_once_a_partition_allows_no_type(towninfo):
    """A partition whose every entity type has been excluded is empty, and every slot applies to it: a repeated
    split on hotels' parking splits it, as on partitions that have never seen that split."""
    parts = PartitionSet(SlotSpace.shared(towninfo))
    assert parts.split("hasparking", "dontcare")
    for t in [t for t in towninfo.values("type")] + ["dontcare"]:
        parts.split("type", t)
    fresh = PartitionSet(parts.space, parts.fixed.copy(), parts.excl.copy(), parts.node.copy(), parts.parent.copy())
    expected = [op[0].tolist() for op in fresh.split("hasparking", "dontcare")]
    assert expected
    assert [op[0].tolist() for op in parts.split("hasparking", "dontcare")] == expected
