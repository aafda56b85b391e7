"""``markers[i].tag_id``: the AprilTag 36h11 id of each marker (default its index), validated."""

from __future__ import annotations

import re

import pytest

import fovgym
from fovgym import ScenarioError
from fovgym.geometry.scenario import TAG_FAMILY_SIZE, Marker, load_scenario


def _doc(*tags):
    d = load_scenario("paper_sim").to_dict()
    for marker, tag in zip(d["markers"], tags):
        if tag is not None:
            marker["tag_id"] = tag
    return d


def test_default_is_the_index_and_old_hashes_stay():
    scenario = fovgym.load_scenario("three_markers")
    assert scenario.tag_ids() == (0, 1, 2)
    assert all(m.tag_id is None for m in scenario.markers)
    assert all("tag_id" not in m for m in scenario.to_dict()["markers"])
    # unset tag ids leave to_dict, and so every cache key of the layouts, as before
    assert load_scenario("paper_sim").content_hash() == "f91656f1d081043c0208"


def test_explicit_ids_round_trip():
    scenario = load_scenario(_doc(42, None))
    assert scenario.tag_ids() == (42, 1)
    again = load_scenario(scenario.to_dict())
    assert again == scenario and again.tag_ids() == (42, 1)
    assert again.content_hash() != load_scenario("paper_sim").content_hash()


@pytest.mark.parametrize("tags, key, text", [
    ((1, None), "markers[1].tag_id", "already used by markers[0]"),
    ((3, 3), "markers[1].tag_id", "already used by markers[0]"),
    ((-1, None), "markers[0].tag_id", f"in [0, {TAG_FAMILY_SIZE - 1}]"),
    ((TAG_FAMILY_SIZE, None), "markers[0].tag_id", "in [0, 586]"),
    ((1.5, None), "markers[0].tag_id", "expected an integer"),
    ((True, None), "markers[0].tag_id", "expected an integer"),
])
def test_bad_ids_name_the_key(tags, key, text):
    with pytest.raises(ScenarioError, match=re.escape(text)) as info:
        load_scenario(_doc(*tags))
    assert info.value.key == key


def test_scenarios_built_in_code_are_checked_too():
    scenario = load_scenario("paper_sim")
    m0, m1 = scenario.markers
    with pytest.raises(ScenarioError, match="markers\\[1\\].tag_id"):
        type(scenario)(**{**scenario.__dict__, "markers": (m0, Marker(m1.center, m1.normal, m1.size, tag_id=0))})
