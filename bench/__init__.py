"""On-demand benchmarks and evaluations (``python -m bench`` lists them).

Each benchmark is a module in this package exposing ``run(argv) -> int``; register it in
:data:`BENCHMARKS` with a one-line description. They use the real maps in
``../shared/data`` and the bench dependency group (scikit-image, skan, networkx).
"""

BENCHMARKS: dict[str, tuple[str, str]] = {
    # name: (module, description)
    "rooms": ("bench.eval_rooms", "room recall/precision (Bormann et al.) on the ipa maps"),
    "engine": ("bench.engine_speed", "inference: 200-room floor in < 5 s; one route on a 16000 px floor in < 2 s"),
    "perception": ("bench.perception_speed", "cogmap perception vs skimage+skan+networkx peer; 16000 px plan"),
    "rmf": ("bench.rmf_lanes", "route lengths between named places against an Open-RMF building's own lanes"),
    "walked": ("bench.walked_length", "walked path vs the 8-connected grid optimum on the ipa maps: median <= 1.05"),
    "serve": ("bench.serve", "cogmap serve under N concurrent loopback clients: p50/p95 of stored routes vs a bare endpoint"),
    "kb": ("bench.kb_speed", "knowledge base: answer p95 < 10 ms in-process, cogmap ask < 0.5 s (200 rooms)"),
    "fuzz": ("bench.fuzz", "hostile inputs for --minutes N: no traceback, hang, nonsense or changed knowledge base"),
    "directions": ("bench.directions_truth", "directions vs generated truth on held-out plans: corner words, door side/ordinal, turns, reversals, <= 3 steps on 200 m"),
    "memory": ("bench.build_memory", "peak RSS of cogmap build against the image's pixels and decoded bytes"),
    "real": ("bench.real_checks", "issue 11's truth-free checks on real plans' knowledge bases: summary = turn steps, reversals, 0 m steps, opposite turns 1 m apart, untold walked corners"),
    "drawings": ("bench.drawings_bar", "issue 9 bar on the public drawings: builds, visible rooms found and reachable, edges and routes crossing a wall"),
}
