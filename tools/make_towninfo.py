"""Regenerate the TownInfo venue database (dm_core/domain/data/towninfo/venues.json), seeded.

Every informable value occurs; every food, drinks x music and stars x parking combination has a venue,
spread over areas, price ranges and landmarks. Run: python tools/make_towninfo.py
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1] / "dm_core" / "domain" / "data" / "towninfo"
ONTOLOGY = json.loads((ROOT / "ontology.json").read_text())
INF = ONTOLOGY["informable"]

STREETS = ["Mill Road", "King Street", "Castle Hill", "Regent Street", "Bridge Street", "Market Lane",
           "Station Road", "Church Lane", "River Walk", "High Street", "Park Terrace", "Green Street",
           "Abbey Road", "Hills Road", "Quayside", "Victoria Avenue", "Newmarket Road", "Trinity Lane"]
AREA_CODE = {"central": "TI1", "north": "TI2", "south": "TI3", "east": "TI4", "west": "TI5", "riverside": "TI6"}
REST_WORDS = ["Golden", "Red", "Little", "Old", "Blue", "Silver", "Royal", "Lucky", "Green", "Bright",
              "Crown", "Jade", "Garden", "Harbour", "Corner", "Saffron", "Olive", "Lotus", "Copper", "Maple"]
REST_NOUNS = {"chinese": ["Dragon", "Panda", "Wok", "Lantern", "Jade Garden"], "english": ["Oak", "Hearth", "Larder", "Table", "Kitchen"],
              "french": ["Bistro", "Brasserie", "Maison", "Cafe Paris", "Petit Cafe"], "indian": ["Tandoor", "Spice House", "Curry Leaf", "Maharaja", "Bombay Grill"],
              "italian": ["Trattoria", "Pizzeria", "Osteria", "Pasta Bar", "Cucina"], "russian": ["Samovar", "Troika", "Dacha", "Kremlin", "Matryoshka"],
              "seafood": ["Oyster Bar", "Fish House", "Lobster Pot", "Catch", "Fish Shack"], "snacks": ["Express", "Snack Bar", "Sandwich Stop", "Deli", "Bite"],
              "fusion": ["Fusion Kitchen", "Atelier", "Lab", "Junction", "Mix"], "thai": ["Bangkok House", "Orchid", "Siam", "Elephant", "Thai Pavilion"]}
BAR_NOUNS = ["Arms", "Tavern", "Inn", "Lounge", "Cellar", "Tap", "Jazz Club", "Social", "Vaults", "Bar"]
BAR_WORDS = ["Kings", "Queens", "Fox and", "Black", "White Horse", "Anchor", "Eagle", "Lamb", "Rose", "Swan",
             "Bell", "Plough", "Ship", "Falcon", "Mermaid", "Crown", "Star", "Feathers", "Wheatsheaf", "Compass",
             "Lion", "Unicorn", "Pelican", "Greyhound"]
HOTEL_WORDS = ["Grand", "Riverside", "Castle View", "Station", "Park", "Abbey", "Regency", "Garden", "Minster",
               "Willow", "Meadow", "Bridge", "Harbour", "Old Mill", "Orchard", "Highfield", "Kingsley", "Lakeside",
               "Belmont", "Ashcroft"]
HOTEL_NOUNS = {"1": "Hostel", "2": "Guest House", "3": "Lodge", "4": "Hotel", "5": "Palace Hotel"}
PRICE_TEXT = {
    "restaurant": {"free": "free community meals", "cheap": "main courses from 5 to 9 pounds",
                   "moderate": "main courses from 10 to 16 pounds", "expensive": "main courses from 18 to 32 pounds"},
    "bar": {"free": "free entry, drinks from 2 pounds", "cheap": "drinks from 2 to 4 pounds",
            "moderate": "drinks from 4 to 7 pounds", "expensive": "drinks from 7 to 14 pounds"},
    "hotel": {"free": "free rooms for volunteers", "cheap": "rooms from 35 to 60 pounds a night",
              "moderate": "rooms from 70 to 110 pounds a night", "expensive": "rooms from 140 to 260 pounds a night"},
}


def main() -> None:
    rng = np.random.default_rng(2015)
    areas, nears, prices = INF["area"], INF["near"], ["cheap", "moderate", "expensive"]
    venues: list[dict[str, str]] = []
    used: set[str] = set()

    def add(kind: str, name: str, **attrs: str) -> None:
        assert name.lower() not in used, name
        used.add(name.lower())
        n = len(venues)
        area = attrs["area"]
        venues.append({
            "name": name.lower(), "type": kind, **attrs,
            "addr": f"{int(rng.integers(1, 120))} {STREETS[n % len(STREETS)]}".lower(),
            "phone": f"{int(rng.integers(200, 999))}-{int(rng.integers(10, 99))}-{int(rng.integers(10, 99))}",
            "postcode": f"{AREA_CODE[area]} {int(rng.integers(1, 9))}{'ABDEFGHJLNPQRSTUWXYZ'[int(rng.integers(0, 20))]}{'ABDEFGHJLNPQRSTUWXYZ'[int(rng.integers(0, 20))]}".lower(),
            "price": PRICE_TEXT[kind][attrs["pricerange"]],
        })

    # The paper's two example venues, fixed.
    venues.append({"name": "the express", "type": "restaurant", "area": "central", "pricerange": "cheap",
                   "near": "cinema", "food": "snacks", "addr": "4 cinema lane", "phone": "728-11-05",
                   "postcode": "ti1 2cx", "price": PRICE_TEXT["restaurant"]["cheap"]})
    venues.append({"name": "kings shilling", "type": "bar", "area": "west", "pricerange": "cheap", "near": "castle",
                   "drinks": "beer", "music": "folk", "addr": "12 castle hill", "phone": "728-64-32",
                   "postcode": "ti5 3ks", "price": PRICE_TEXT["bar"]["cheap"]})
    used.update({"the express", "kings shilling"})

    k = 0
    for fi, food in enumerate(INF["food"]):
        for j in range(5):
            area = areas[(fi + j) % len(areas)]
            price = prices[(2 * fi + j + 1) % 3]
            if food == "snacks" and j == 3:
                price = "free"
            near = nears[k % len(nears)]
            noun = REST_NOUNS[food][j]
            name = f"the {REST_WORDS[k % len(REST_WORDS)]} {noun}"
            if name.lower() in used:
                name = f"{REST_WORDS[(k + 7) % len(REST_WORDS)]} {noun}"
            add("restaurant", name, area=area, pricerange=price, near=near, food=food)
            k += 1
    for bi, (drink, music) in enumerate(itertools.product(INF["drinks"], INF["music"])):
        if (drink, music) == ("beer", "folk"):
            drink, music = "beer", "rock"
        area = areas[(bi * 5) % len(areas)]
        price = "free" if bi in (3, 17) else prices[bi % 3]
        name = f"the {BAR_WORDS[bi]} {BAR_NOUNS[bi % len(BAR_NOUNS)]}"
        add("bar", name, area=area, pricerange=price, near=nears[(bi * 3) % len(nears)], drinks=drink, music=music)
    for hi, (stars, parking) in enumerate(itertools.product(INF["stars"], INF["hasparking"])):
        for j in range(2):
            idx = 2 * hi + j
            area = areas[(idx * 7 + j) % len(areas)]
            base = {"1": 0, "2": 0, "3": 1, "4": 1, "5": 2}[stars]
            price = prices[min(2, base + j)] if not (stars == "1" and j == 1 and parking == "no") else "free"
            name = f"{HOTEL_WORDS[idx]} {HOTEL_NOUNS[stars]}"
            add("hotel", name, area=area, pricerange=price, near=nears[(idx * 5) % len(nears)],
                stars=stars, hasparking=parking)

    for slot, values in INF.items():
        seen = {v[slot] for v in venues if slot in v}
        missing = set(values) - seen
        assert not missing, (slot, missing)
    (ROOT / "venues.json").write_text(json.dumps(venues, indent=1) + "\n")
    print(f"wrote {len(venues)} venues to {ROOT / 'venues.json'}")


if __name__ == "__main__":
    main()
