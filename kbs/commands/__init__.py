"""Sub-commands of ``cogmap``; see :mod:`kbs.cli`. Each module: ``register(subparsers)``."""
