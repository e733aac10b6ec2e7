"""Audit aid (issue 11, docs/audit-real-plans.md): routes between random named rooms of a
built knowledge base, each answer printed.

    .venv/bin/python bench/sample_routes.py DB N [SEED]

DB: a SQLite file built by `cogmap build`. For a building (several levels), pairs may span
levels. Answers are derived, not stored (copy a knowledge base you want kept as it is). A
route's picture: `cogmap route --from A --to B --db DB --png out.png`."""
import json
import random
import subprocess
import sys

from kbs import wayfinding
from kbs.store import Store

db, n = sys.argv[1], int(sys.argv[2])
seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
rules = wayfinding.load_rules(None)
store = Store(db if "://" in db else f"sqlite:///{db}", create=False)
out = subprocess.run([sys.executable, "-m", "kbs", "places", "--json", "--db", db],
                     capture_output=True, text=True, check=True)
rooms = [p for p in json.loads(out.stdout) if p.get("kind") == "room" and p.get("name")]
rng = random.Random(seed)
for _ in range(n if len(rooms) > 1 else 0):
    a, b = rng.sample(rooms, 2)
    plan = a.get("plan") if a.get("plan") == b.get("plan") else None
    try:
        with store.snapshot():
            ends = wayfinding.route_ends(store, plan, a["name"], b["name"])
            ans, _ = wayfinding.find(store, ends, rules=rules)
        print(f"## {a['name']} -> {b['name']}  ({a.get('plan')} -> {b.get('plan')})")
        print(ans.text())
    except Exception as e:  # noqa: BLE001 - an audit tool: report and go on
        print(f"## {a['name']} -> {b['name']}: ERROR {type(e).__name__}: {e}")
