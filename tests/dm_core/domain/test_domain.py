import itertools

from dm_core.domain import DONTCARE, load_domain, shipped_domains


def test_shipped_domains_are_listed():
    assert {"towninfo", "camrestaurants"} <= set(shipped_domains())


def test_towninfo_has_every_informable_value_and_the_details(towninfo):
    assert len(towninfo.db) >= 80
    for slot, values in towninfo.informable.items():
        seen = {v[slot] for v in towninfo.db.venues if slot in v}
        assert seen == set(values), slot
    for v in towninfo.db.venues:
        for field in ("name", "addr", "phone", "postcode", "price"):
            assert v.get(field), (v["name"], field)
        allowed = set(towninfo.slots_for(v["type"])) | {"type", "name", "addr", "phone", "postcode", "price"}
        assert set(v) <= allowed, v["name"]
    assert towninfo.db.by_name("the express")["food"] == "snacks"
    assert towninfo.db.by_name("kings shilling")["phone"] == "728-64-32"


def test_hotels_have_no_food(towninfo):
    hotels = towninfo.db.query({"type": "hotel"})
    assert hotels and all("food" not in h for h in hotels)
    assert towninfo.slots_for("hotel") == ("area", "pricerange", "near", "stars", "hasparking")


def test_query_matches_a_scan(towninfo):
    db = towninfo.db
    for area, price in itertools.product(towninfo.values("area"), towninfo.values("pricerange") + (DONTCARE,)):
        cons = {"type": "restaurant", "area": area, "pricerange": price}
        expect = [v for v in db.venues if db.matches(v, cons)]
        assert db.query(cons) == expect
        assert db.count(cons) == len(expect)


def test_excluded_values(towninfo):
    db = towninfo.db
    got = db.query({"type": "restaurant"}, {"food": {"chinese", "indian"}})
    assert got and all(v["food"] not in ("chinese", "indian") for v in got)
    assert len(got) == db.count({"type": "restaurant"}) - db.count({"food": "chinese"}) - db.count({"food": "indian"})


def test_camrestaurants_loads_from_pydial_files(camrest):
    assert camrest.entity_slot is None and camrest.entity_types == ("restaurant",)
    assert set(camrest.informable) == {"food", "pricerange", "area"}
    assert len(camrest.values("food")) == 91
    assert len(camrest.db) == 110
    assert all(v.get("description") != "not available" for v in camrest.db.venues)
    assert camrest.db.count({"food": "chinese", "area": "centre"}) > 0
    assert camrest.entity_type_of({}) == "restaurant"


def test_pydial_rules_file_path_loads(camrest):
    d = load_domain(camrest.source)
    assert d.name == "CamRestaurants" and len(d.db) == 110
